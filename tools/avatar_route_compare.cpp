// The evidence for which route drives an ARKit avatar (avatar_driver.h): for traces of
// `mimic replay --trace` with that avatar, how closely the avatar's own landmark vertices
// (found automatically, read from the cache) follow the person's tracked landmarks on
// franck.webm's laughs (frames 60-84), both in the canonical face frame (units of IOD),
// relative to their neutrals (the person's: per-landmark median of frames 140 on, calm).
// Prints the RMS landmark error (all 68 and the mouth, 48-67; beside it the error of a
// motionless avatar), and the mouth widening (48-54) and opening (51-57) of both.
// Usage: avatar_route_compare <avatar.glb> <cache dir> <trace.jsonl>...
// Not built by default (cmake --build build --target avatar_route_compare).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "avatar/model/gltf_loader.h"
#include "avatar/motion/landmark_track.h"
#include "avatar/motion/motion_signals.h"
#include "avatar/retarget/correspondence.h"
#include "avatar/retarget/landmark_retarget.h"
#include "render/gl/landmark_finder.h"
using namespace mimic;
int main(int argc, char** argv) {
  if (argc < 4)
    return std::fprintf(stderr,
                        "usage: avatar_route_compare <avatar.glb> <cache dir> <trace.jsonl>...\n"),
           2;
  auto model = avatar::loadGltf(argv[1]);
  if (!model) return std::fprintf(stderr, "%s\n", model.error().message.c_str()), 1;
  avatar::CorrespondenceOptions o;
  o.cacheDir = argv[2];
  auto r = avatar::resolveLandmarks(*model, o, render::glLandmarkFinder());
  if (!r) return std::fprintf(stderr, "%s\n", r.error().message.c_str()), 1;
  std::printf("%s\n", r->message.c_str());
  auto ret = avatar::LandmarkRetargeter::create(*model);
  if (!ret) return std::fprintf(stderr, "%s\n", ret.error().message.c_str()), 1;
  for (int t = 3; t < argc; ++t) {
    std::ifstream in(argv[t]);
    std::vector<avatar::Shape68> person, av;
    std::vector<int64_t> seq;
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      if (j["status"] != "ok") continue;
      avatar::Shape68 s{};
      for (int i = 0; i < 68; ++i)
        s[i] = {j["landmarks"][i][0].get<double>(), j["landmarks"][i][1].get<double>()};
      auto f = avatar::canonicalFrame(s);
      for (int i = 0; i < 68; ++i) s[i] = f.apply(s[i]);
      person.push_back(s);
      std::vector<float> w(model->channels.size(), 0.f);
      for (size_t c = 0; c < model->channels.size(); ++c)
        w[c] = j["avatar"]["weights"].value(model->channels[c].name, 0.0);
      avatar::Shape68 d{};
      ret->displacementOf(w, d);
      av.push_back(d);
      seq.push_back(j["seq"].get<int64_t>());
    }
    // person neutral: per-landmark median over frames 140-300 (calm)
    avatar::Shape68 pn{};
    for (int i = 0; i < 68; ++i)
      for (int k = 0; k < 2; ++k) {
        std::vector<double> v;
        for (size_t f = 0; f < person.size(); ++f)
          if (seq[f] >= 140) v.push_back(person[f][i][k]);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        pn[i][k] = v[v.size() / 2];
      }
    double errAll = 0, errMouth = 0, zeroAll = 0, zeroMouth = 0;
    int n = 0;
    double pw = 0, aw = 0, po = 0, ao = 0;
    for (size_t f = 0; f < person.size(); ++f) {
      if (seq[f] < 60 || seq[f] >= 85) continue;
      ++n;
      for (int i = 0; i < 68; ++i) {
        const auto pd = person[f][i] - pn[i];
        const double e = (pd - av[f][i]).squaredNorm(), z = pd.squaredNorm();
        errAll += e;
        zeroAll += z;
        if (i >= 48) errMouth += e, zeroMouth += z;
      }
      auto N = ret->neutral();
      pw += (person[f][54] - person[f][48]).norm() - (pn[54] - pn[48]).norm();
      aw += ((N[54] + av[f][54]) - (N[48] + av[f][48])).norm() - (N[54] - N[48]).norm();
      po += (person[f][57] - person[f][51]).norm() - (pn[57] - pn[51]).norm();
      ao += ((N[57] + av[f][57]) - (N[51] + av[f][51])).norm() - (N[57] - N[51]).norm();
    }
    std::printf(
        "%s: laugh frames %d: RMS landmark error (iod) all %.4f (neutral avatar %.4f), mouth %.4f "
        "(%.4f); mouth widening person %.3f avatar %.3f; opening person %.3f avatar %.3f\n",
        argv[t], n, std::sqrt(errAll / (68.0 * n)), std::sqrt(zeroAll / (68.0 * n)),
        std::sqrt(errMouth / (20.0 * n)), std::sqrt(zeroMouth / (20.0 * n)), pw / n, aw / n, po / n,
        ao / n);
  }
}
