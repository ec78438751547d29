#include "avatar/retarget/correspondence.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "avatar/model/landmark_file.h"
#include "core/atomic_file.h"

namespace mimic::avatar {

const char* toString(LandmarkSource source) {
  switch (source) {
    case LandmarkSource::kNone:
      return "none";
    case LandmarkSource::kFile:
      return "file";
    case LandmarkSource::kSidecar:
      return "sidecar";
    case LandmarkSource::kCache:
      return "cache";
    case LandmarkSource::kDetected:
      return "detected";
  }
  return "?";
}

std::string defaultCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return std::string(xdg) + "/mimic";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.cache/mimic";
  return "";
}

std::string landmarkCachePath(const std::string& cacheDir, const std::string& hash,
                              int finderVersion) {
  std::string key = hash;
  for (char& c : key)
    if (c == ':' || c == '/') c = '-';
  return cacheDir + "/landmarks/" + key + "-v" + std::to_string(finderVersion) + ".json";
}

core::Result<Correspondence> resolveLandmarks(AvatarModel& model,
                                              const CorrespondenceOptions& options,
                                              const LandmarkFinder& finder) {
  namespace fs = std::filesystem;
  Correspondence out;
  const std::string name = fs::path(model.sourcePath).filename().string();
  if (model.landmarks.size() == 68) {
    out.source = LandmarkSource::kFile;
    out.message = name + ": landmark vertices from the file (extras mimic_ibug68)";
    return out;
  }
  model.landmarks.clear();

  if (options.sidecarPath == kNoLandmarks) {
    out.message = name + ": landmark vertices not used (--avatar-landmarks " + kNoLandmarks + ")";
    return out;
  }
  // 2. A sidecar by hand: a given one must exist; the conventional one is optional.
  std::string sidecar = options.sidecarPath;
  if (!sidecar.empty() && !fs::exists(sidecar))
    return core::fail(sidecar + ": landmark file not found");
  if (sidecar.empty() && !model.sourcePath.empty() && fs::exists(sidecarPathFor(model.sourcePath)))
    sidecar = sidecarPathFor(model.sourcePath);
  if (!sidecar.empty()) {
    auto file = readLandmarkFile(sidecar, model);
    if (!file) return std::unexpected(file.error());
    model.landmarks = file->landmarks;
    out.source = LandmarkSource::kSidecar;
    out.path = sidecar;
    out.message = name + ": landmark vertices from " + sidecar;
    return out;
  }
  if (!options.detect || !finder.find) {
    out.message = name + ": no landmark vertices (none in the file, no sidecar " +
                  sidecarPathFor(model.sourcePath) + ")";
    return out;
  }

  // 3. The cache, keyed by the avatar's bytes and the finder's version.
  std::string hash, cachePath;
  const std::string cacheDir = options.cacheDir.empty() ? defaultCacheDir() : options.cacheDir;
  if (auto h = hashFileContent(model.sourcePath)) {
    hash = *h;
    if (!cacheDir.empty()) cachePath = landmarkCachePath(cacheDir, hash, finder.version);
  } else {
    out.warnings.push_back(h.error().message + " (landmarks not cached)");
  }
  if (!cachePath.empty() && fs::exists(cachePath)) {
    auto cached = readLandmarkFile(cachePath, model);
    if (cached && cached->avatarHash == hash) {
      model.landmarks = cached->landmarks;
      out.source = LandmarkSource::kCache;
      out.path = cachePath;
      out.message = name + ": landmark vertices found automatically earlier, read from the cache " +
                    cachePath;
      return out;
    }
    out.warnings.push_back("ignoring the landmark cache " + cachePath + " (" +
                           (cached ? "it is for another avatar file, hash " + cached->avatarHash
                                   : cached.error().message) +
                           "); finding the landmarks again");
  }

  // An avatar on whose render no face was found before: the message again, no render.
  const std::string noFacePath =
      cachePath.empty() ? "" : cachePath.substr(0, cachePath.size() - 5) + ".noface";
  if (!noFacePath.empty() && fs::exists(noFacePath)) {
    std::ifstream in(noFacePath);
    std::stringstream text;
    text << in.rdbuf();
    if (!text.str().empty()) {
      out.path = noFacePath;
      out.message = text.str() + " (found earlier: " + noFacePath + ")";
      return out;
    }
  }

  // 4. Automatically: the finder (render, detect, pick).
  const auto start = std::chrono::steady_clock::now();
  auto found = finder.find(model);
  out.rendered = true;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!found) {
    out.message = found.error().message;
    // Remembered (same key as the landmarks), so the next run does not render again.
    if (!noFacePath.empty() && found.error().message.find(kNoFaceFound) != std::string::npos) {
      std::error_code ec;
      fs::create_directories(fs::path(noFacePath).parent_path(), ec);
      if (auto written = core::writeFileAtomic(noFacePath, found.error().message); !written)
        out.warnings.push_back(written.error().message + " (not cached)");
      else
        out.path = noFacePath;
    }
    return out;
  }
  model.landmarks = found->landmarks;
  out.source = LandmarkSource::kDetected;
  char took[160];
  std::snprintf(took, sizeof took,
                "%.2f s: dlib models %.2f, renders %.2f, detection %.2f, picking %.2f", out.seconds,
                found->loadSeconds, found->renderSeconds, found->detectSeconds, found->pickSeconds);
  out.message = name + ": landmark vertices found automatically on a frontal render (" + took + ")";
  if (!cachePath.empty()) {
    LandmarkFile file{model.landmarks, hash,
                      "detected (finder v" + std::to_string(finder.version) + ")"};
    if (auto written = writeLandmarkFile(cachePath, file, model); !written) {
      out.warnings.push_back(written.error().message + " (landmarks not cached)");
    } else {
      out.path = cachePath;
      out.message += ", cached in " + cachePath;
    }
  }
  return out;
}

}  // namespace mimic::avatar
