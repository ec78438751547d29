// Writes the generated part of the fuzz seed corpus (fuzz/corpus/): tiny GLBs (a plain
// triangle with a morph target, and the same compressed with EXT_meshopt_compression) and a
// tiny recorded session (session.json, timestamps.csv and one 8x8 JPEG joined as fuzz_session
// reads them). Not part of the build; run by hand when the formats change:
//   g++ -std=c++20 -O1 fuzz/make_seeds.cpp -o /tmp/make_seeds $(pkg-config --cflags --libs opencv4) \
//       -lmeshoptimizer && /tmp/make_seeds fuzz/corpus
// The other seeds are the repository's own small files (config/mimic.toml, tests/fixtures/).
#include <meshoptimizer.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../tests/avatar/glb_builder.h"

using nlohmann::json;
using mimic::testing::makeGlb;
using mimic::testing::putU32;

namespace {

void write(const std::string& path, const void* data, size_t size) {
  std::ofstream(path, std::ios::binary).write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

template <class T>
void append(std::vector<uint8_t>& bin, const std::vector<T>& v) {
  while (bin.size() % 4) bin.push_back(0);
  const auto* p = reinterpret_cast<const uint8_t*>(v.data());
  bin.insert(bin.end(), p, p + v.size() * sizeof(T));
}

// A triangle (positions, u16 indices) with one morph target named like an ARKit blendshape.
json triangleDoc(size_t posAt, size_t idxAt, size_t morphAt, size_t binSize) {
  return {{"asset", {{"version", "2.0"}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"name", "head"}, {"mesh", 0}}}},
          {"meshes",
           {{{"name", "head"},
             {"extras", {{"targetNames", {"jawOpen"}}}},
             {"primitives",
              {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"targets", {{{"POSITION", 2}}}}}}}}}},
          {"accessors",
           {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
             {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
            {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}},
            {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
             {"min", {0, -0.1, 0}}, {"max", {0, 0, 0}}}}},
          {"bufferViews",
           {{{"buffer", 0}, {"byteOffset", posAt}, {"byteLength", 36}},
            {{"buffer", 0}, {"byteOffset", idxAt}, {"byteLength", 6}},
            {{"buffer", 0}, {"byteOffset", morphAt}, {"byteLength", 36}}}},
          {"buffers", {{{"byteLength", binSize}}}}};
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "fuzz/corpus";
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint16_t> idx = {0, 1, 2};
  const std::vector<float> morph = {0, 0, 0, 0, -0.1f, 0, 0, 0, 0};
  {
    std::vector<uint8_t> bin;
    append(bin, pos);
    const size_t idxAt = bin.size();
    append(bin, idx);
    while (bin.size() % 4) bin.push_back(0);
    const size_t morphAt = bin.size();
    append(bin, morph);
    auto glb = makeGlb(triangleDoc(0, idxAt, morphAt, bin.size()), bin);
    write(dir + "/fuzz_gltf/triangle.glb", glb.data(), glb.size());
  }
  {  // The same triangle, every view compressed (buffer 1 is the fallback they decode into).
    const std::string ext = "EXT_meshopt_compression";
    std::vector<uint8_t> bin;
    json views = json::array();
    size_t fallback = 0;
    auto stream = [&](std::vector<uint8_t> enc, json e, size_t decoded) {
      while (bin.size() % 4) bin.push_back(0);
      e["buffer"] = 0;
      e["byteOffset"] = bin.size();
      e["byteLength"] = enc.size();
      bin.insert(bin.end(), enc.begin(), enc.end());
      views.push_back({{"buffer", 1}, {"byteOffset", fallback}, {"byteLength", decoded},
                       {"extensions", {{ext, e}}}});
      fallback += (decoded + 3) / 4 * 4;
    };
    std::vector<uint8_t> enc(meshopt_encodeVertexBufferBound(3, 12));
    enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), pos.data(), 3, 12));
    stream(enc, {{"byteStride", 12}, {"count", 3}, {"mode", "ATTRIBUTES"}}, 36);
    std::vector<uint8_t> ienc(meshopt_encodeIndexBufferBound(3, 3));
    const std::vector<unsigned> idx32 = {0, 1, 2};
    std::vector<uint16_t> idx16 = idx;
    ienc.resize(meshopt_encodeIndexBuffer(ienc.data(), ienc.size(), idx16.data(), 3));
    stream(ienc, {{"byteStride", 2}, {"count", 3}, {"mode", "TRIANGLES"}}, 6);
    std::vector<uint8_t> menc(meshopt_encodeVertexBufferBound(3, 12));
    menc.resize(meshopt_encodeVertexBuffer(menc.data(), menc.size(), morph.data(), 3, 12));
    stream(menc, {{"byteStride", 12}, {"count", 3}, {"mode", "ATTRIBUTES"}}, 36);
    json doc = triangleDoc(0, 0, 0, 0);
    doc["bufferViews"] = views;
    doc["buffers"] = {{{"byteLength", bin.size()}},
                      {{"byteLength", fallback}, {"extensions", {{ext, {{"fallback", true}}}}}}};
    doc["extensionsUsed"] = {ext};
    doc["extensionsRequired"] = {ext};
    auto glb = makeGlb(doc, bin);
    write(dir + "/fuzz_gltf/triangle_meshopt.glb", glb.data(), glb.size());
  }
  {  // A finished two-frame session and an unfinished one (a torn last timestamps line).
    cv::Mat img(8, 8, CV_8UC3, cv::Scalar(40, 120, 200));
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 50});
    const std::string n = std::to_string(jpeg.size());
    auto session = [&](bool complete) {
      json j = {{"format", "mimic-session"}, {"version", 1}, {"mimic_version", "0.1.0"},
                {"source", "fuzz"}, {"device", ""}, {"pixel_format", "MJPEG"}, {"width", 8},
                {"height", 8}, {"fps", 30.0}, {"jpeg_quality", 50}, {"frames", "frames.mjpeg"},
                {"timestamps", "timestamps.csv"}, {"trace", "trace.jsonl"}, {"complete", complete}};
      if (complete) j["frame_count"] = 2;
      std::string text = j.dump(2) + "\n--mimic-fuzz--\n";
      text += "seq,capture_us,arrival_us,offset,bytes\n0,1000,1500,0," + n + "\n1,34333,34900," + n + "," + n + "\n";
      if (!complete) text += "2,67666,6";
      text += "\n--mimic-fuzz--\n";
      text.append(jpeg.begin(), jpeg.end());
      text.append(jpeg.begin(), jpeg.end());
      return text;
    };
    const std::string done = session(true), killed = session(false);
    write(dir + "/fuzz_session/complete.session", done.data(), done.size());
    write(dir + "/fuzz_session/killed.session", killed.data(), killed.size());
  }
  return 0;
}
