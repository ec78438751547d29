// EXT_meshopt_compression decoding (issue 13, item 6) against references: a GLB built here from
// known vertices and indices compressed with libmeshoptimizer's own encoders must decode to those
// exact values; every compressed view of the shared facecap avatar must match what the library
// decodes from the same stream directly; and the error branches give their exact messages.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <fstream>
#include <iterator>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include "avatar/model/meshopt_decode.h"
#include "glb_builder.h"

namespace mimic::avatar {
namespace {

using nlohmann::json;
using mimic::testing::makeGlb;
using mimic::testing::putU32;
const std::string kExt = "EXT_meshopt_compression";

uint32_t getU32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

struct Parsed {
  json doc;
  std::vector<uint8_t> bin;
  // The bytes of buffer view v (in buffer 0, the binary chunk).
  std::vector<uint8_t> view(int v) const {
    const json& bv = doc["bufferViews"][v];
    EXPECT_EQ(bv.value("buffer", 0), 0);
    const size_t off = bv.value("byteOffset", size_t{0}), len = bv["byteLength"].get<size_t>();
    EXPECT_LE(off + len, bin.size());
    return {bin.begin() + off, bin.begin() + off + len};
  }
};

Parsed parseGlb(const std::vector<uint8_t>& glb) {
  Parsed p;
  size_t at = 12;
  while (at + 8 <= glb.size()) {
    const uint32_t length = getU32(glb, at), type = getU32(glb, at + 4);
    const auto* data = glb.data() + at + 8;
    if (type == 0x4E4F534A) p.doc = json::parse(std::string(data, data + length));
    if (type == 0x004E4942) p.bin.assign(data, data + length);
    at += 8 + length;
  }
  return p;
}

template <class T>
std::vector<uint8_t> bytesOf(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// Known data: 5 quantised positions (uint16 x, y, z, pad), 2 triangles, an index sequence,
// 3 normals through the OCTAHEDRAL filter and 2 float3+pad through EXPONENTIAL.
const std::vector<uint16_t> kPositions = {0,    0,   0,     0, 1000, 0,    0,     0, 0, 1000,
                                          0,    0,   0,     0, 1000, 0,    65535, 1, 2, 0};
const std::vector<uint32_t> kTriangles = {0, 1, 2, 2, 1, 3};
const std::vector<uint32_t> kSequence = {4, 0, 3, 1, 2, 70000};
const std::vector<float> kNormals = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};  // x, y, z (+w)
const std::vector<float> kExpValues = {1.5f, -2.25f, 0.125f, 0, 1024, 3, -0.5f, 0};

struct Synthetic {
  json doc;
  std::vector<uint8_t> bin;
};

// One compressed stream per view, all in the GLB chunk (buffer 0); buffer 1 is the empty
// fallback the views point at. Views: 0 positions, 1 triangles (u16), 2 sequence (u32),
// 3 normals (i16 oct), 4 exp floats, 5 plain (uncompressed) bytes.
Synthetic makeSynthetic() {
  Synthetic s;
  json views = json::array();
  size_t fallback = 0;
  auto addStream = [&](std::vector<uint8_t> stream, json ext, size_t decodedSize) {
    while (s.bin.size() % 4) s.bin.push_back(0);
    ext["buffer"] = 0;
    ext["byteOffset"] = s.bin.size();
    ext["byteLength"] = stream.size();
    s.bin.insert(s.bin.end(), stream.begin(), stream.end());
    json v = {{"buffer", 1}, {"byteOffset", fallback}, {"byteLength", decodedSize},
              {"extensions", {{kExt, ext}}}};
    fallback += decodedSize;
    views.push_back(v);
  };
  {
    std::vector<uint8_t> enc(meshopt_encodeVertexBufferBound(5, 8));
    enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), kPositions.data(), 5, 8));
    addStream(enc, {{"byteStride", 8}, {"count", 5}, {"mode", "ATTRIBUTES"}}, 40);
  }
  {
    std::vector<uint8_t> enc(meshopt_encodeIndexBufferBound(6, 4));
    enc.resize(meshopt_encodeIndexBuffer(enc.data(), enc.size(), kTriangles.data(), 6));
    addStream(enc, {{"byteStride", 2}, {"count", 6}, {"mode", "TRIANGLES"}}, 12);
  }
  {
    std::vector<uint8_t> enc(meshopt_encodeIndexSequenceBound(6, 70001));
    enc.resize(meshopt_encodeIndexSequence(enc.data(), enc.size(), kSequence.data(), 6));
    addStream(enc, {{"byteStride", 4}, {"count", 6}, {"mode", "INDICES"}}, 24);
  }
  {
    std::vector<int16_t> oct(3 * 4);
    meshopt_encodeFilterOct(oct.data(), 3, 8, 16, kNormals.data());
    std::vector<uint8_t> enc(meshopt_encodeVertexBufferBound(3, 8));
    enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), oct.data(), 3, 8));
    addStream(enc, {{"byteStride", 8}, {"count", 3}, {"mode", "ATTRIBUTES"}, {"filter", "OCTAHEDRAL"}},
              24);
  }
  {
    std::vector<uint32_t> ex(2 * 4);
    meshopt_encodeFilterExp(ex.data(), 2, 16, 24, kExpValues.data());
    std::vector<uint8_t> enc(meshopt_encodeVertexBufferBound(2, 16));
    enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), ex.data(), 2, 16));
    addStream(enc, {{"byteStride", 16}, {"count", 2}, {"mode", "ATTRIBUTES"}, {"filter", "EXPONENTIAL"}},
              32);
  }
  while (s.bin.size() % 4) s.bin.push_back(0);
  const size_t plainAt = s.bin.size();
  for (uint8_t b : {9, 8, 7, 6}) s.bin.push_back(b);
  views.push_back({{"buffer", 0}, {"byteOffset", plainAt}, {"byteLength", 4}});
  s.doc = {{"asset", {{"version", "2.0"}}},
           {"extensionsUsed", {kExt}},
           {"extensionsRequired", {kExt}},
           {"buffers",
            {{{"byteLength", s.bin.size()}},
             {{"byteLength", fallback}, {"extensions", {{kExt, {{"fallback", true}}}}}}}},
           {"bufferViews", views}};
  return s;
}

TEST(MeshoptDecode, SyntheticStreamsDecodeToTheValuesEncoded) {
  const Synthetic s = makeSynthetic();
  const std::vector<uint8_t> glb = makeGlb(s.doc, s.bin);
  ASSERT_TRUE(glbUsesMeshopt(glb));
  auto decoded = decodeMeshoptGlb(glb, "synthetic.glb");
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_FALSE(glbUsesMeshopt(*decoded)) << "the extension is removed";
  const Parsed p = parseGlb(*decoded);
  ASSERT_EQ(p.doc["buffers"].size(), 1u) << "the fallback buffer is dropped";
  EXPECT_EQ(p.doc["buffers"][0]["byteLength"], p.bin.size());
  EXPECT_FALSE(p.doc.contains("extensionsRequired"));

  EXPECT_EQ(p.view(0), bytesOf(kPositions));
  EXPECT_EQ(p.view(1), bytesOf(std::vector<uint16_t>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(p.view(2), bytesOf(kSequence));
  // Octahedral, 16 bit: the unit axes come back as full-scale signed normalised integers.
  std::vector<int16_t> normals(12);
  const auto n = p.view(3);
  ASSERT_EQ(n.size(), 24u);
  std::memcpy(normals.data(), n.data(), 24);
  EXPECT_EQ(normals[0], 32767);
  EXPECT_EQ(normals[1], 0);
  EXPECT_EQ(normals[2], 0);
  EXPECT_EQ(normals[5], 32767);
  EXPECT_EQ(normals[10], 32767);
  // Exponential with a 24-bit mantissa: these values are exact.
  std::vector<float> values(8);
  const auto e = p.view(4);
  ASSERT_EQ(e.size(), 32u);
  std::memcpy(values.data(), e.data(), 32);
  for (int i : {0, 1, 2, 4, 5, 6}) EXPECT_EQ(values[i], kExpValues[i]) << i;
  EXPECT_EQ(p.view(5), (std::vector<uint8_t>{9, 8, 7, 6})) << "plain views are kept";
}

std::string errorOf(const json& doc, const std::vector<uint8_t>& bin) {
  auto r = decodeMeshoptGlb(makeGlb(doc, bin), "x.glb");
  return r ? std::string("(decoded)") : r.error().message;
}

// Found by fuzz/fuzz_gltf: a stream whose byteStride was missing (0) reached
// meshopt_decodeVertexBuffer, whose assertion aborted the process. Parameters libmeshoptimizer
// asserts on, absurd sizes and members of the wrong type are now refused with a message.
TEST(MeshoptDecode, StreamParametersTheLibraryAssertsOnAreRefused) {
  auto withStream = [](int view, const char* key, const json& value) {
    Synthetic s = makeSynthetic();
    json& ext = s.doc["bufferViews"][view]["extensions"][kExt];
    if (value.is_null())
      ext.erase(key);
    else
      ext[key] = value;
    return errorOf(s.doc, s.bin);
  };
  const std::string x = "x.glb: " + kExt + " ";
  EXPECT_EQ(withStream(0, "byteStride", nullptr),
            x + "ATTRIBUTES byteStride 0 is not a multiple of 4 in 4..256");
  EXPECT_EQ(withStream(0, "byteStride", 260),
            x + "ATTRIBUTES byteStride 260 is not a multiple of 4 in 4..256");
  EXPECT_EQ(withStream(0, "byteStride", 6),
            x + "ATTRIBUTES byteStride 6 is not a multiple of 4 in 4..256");
  EXPECT_EQ(withStream(1, "byteStride", 3), x + "TRIANGLES byteStride 3 is not 2 or 4");
  EXPECT_EQ(withStream(1, "count", 4), x + "TRIANGLES count 4 is not a multiple of 3");
  EXPECT_EQ(withStream(2, "byteStride", 8), x + "INDICES byteStride 8 is not 2 or 4");
  EXPECT_EQ(withStream(3, "byteStride", 12), x + "OCTAHEDRAL byteStride 12 is not 4 or 8");
  EXPECT_EQ(withStream(1, "filter", "OCTAHEDRAL"), x + "TRIANGLES stream with filter OCTAHEDRAL");
  // 2^40 vertices of 8 bytes: refused before allocating 8 TiB.
  EXPECT_EQ(withStream(0, "count", uint64_t{1} << 40),
            x + "stream of 1099511627776 x 8 bytes is larger than 64 MiB");
  const std::string wrongType = withStream(0, "count", "many");
  const std::string malformed = "x.glb: EXT_meshopt_compression: malformed glTF JSON (";
  EXPECT_EQ(wrongType.substr(0, malformed.size()), malformed);
}

TEST(MeshoptDecode, CorruptStreamIsRefusedWithTheLibrarysCode) {
  Synthetic s = makeSynthetic();
  json& ext = s.doc["bufferViews"][0]["extensions"][kExt];
  const size_t at = ext["byteOffset"], length = ext["byteLength"];
  // Truncated: the stream ends before its data does.
  ext["byteLength"] = length - 6;
  std::vector<uint8_t> out(40);
  const int rc = meshopt_decodeVertexBuffer(out.data(), 5, 8, s.bin.data() + at, length - 6);
  ASSERT_NE(rc, 0) << "the reference decoder must refuse the truncated stream too";
  EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " stream is corrupt (meshoptimizer error " +
                                       std::to_string(rc) + ")");
  // A damaged header byte (unknown encoding version).
  ext["byteLength"] = length;
  s.bin[at] = 0xff;
  const int rc2 = meshopt_decodeVertexBuffer(out.data(), 5, 8, s.bin.data() + at, length);
  ASSERT_NE(rc2, 0);
  EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " stream is corrupt (meshoptimizer error " +
                                       std::to_string(rc2) + ")");
}

TEST(MeshoptDecode, UnsupportedFilterModeAndBuffersAreNamed) {
  {
    Synthetic s = makeSynthetic();
    s.doc["bufferViews"][0]["extensions"][kExt]["filter"] = "SPHERICAL";
    EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " filter SPHERICAL is not supported");
  }
  {
    Synthetic s = makeSynthetic();
    s.doc["bufferViews"][1]["extensions"][kExt]["mode"] = "POINTS";
    EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " mode POINTS is not supported");
  }
  {
    Synthetic s = makeSynthetic();
    s.doc["buffers"][0]["uri"] = "external.bin";
    EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " with an external buffer is not supported");
  }
  {
    Synthetic s = makeSynthetic();
    s.doc["bufferViews"][2]["extensions"][kExt]["buffer"] = 1;
    EXPECT_EQ(errorOf(s.doc, s.bin),
              "x.glb: " + kExt + " source buffer 1 is not the GLB binary chunk (not supported)");
  }
  {
    // Past the end of the chunk as read, though within the decoded data of views 0 and 1
    // that the decoder appends to it before reaching view 2.
    Synthetic s = makeSynthetic();
    s.doc["bufferViews"][2]["extensions"][kExt]["byteOffset"] = s.bin.size();
    EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " stream lies outside the binary chunk");
    s.doc["bufferViews"][2]["extensions"][kExt]["byteOffset"] = 0;
    s.doc["bufferViews"][2]["extensions"][kExt]["byteLength"] = s.bin.size() + 1;
    EXPECT_EQ(errorOf(s.doc, s.bin), "x.glb: " + kExt + " stream lies outside the binary chunk");
  }
  EXPECT_EQ(decodeMeshoptGlb({1, 2, 3}, "x.glb").error().message,
            "x.glb: not a binary glTF (GLB) file");
}

TEST(MeshoptDecode, FacecapViewsMatchTheLibraryDecodingTheSameStreams) {
  const std::string path = MIMIC_SHARED_DIR "/avatars/facecap_meshopt.glb";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  const std::vector<uint8_t> glb{std::istreambuf_iterator<char>(in), {}};
  const Parsed original = parseGlb(glb);
  auto decoded = decodeMeshoptGlb(glb, path);
  ASSERT_TRUE(decoded) << decoded.error().message;
  const Parsed p = parseGlb(*decoded);
  ASSERT_EQ(p.doc["bufferViews"].size(), original.doc["bufferViews"].size());
  int compared = 0;
  std::set<std::string> modes;
  for (size_t v = 0; v < original.doc["bufferViews"].size(); ++v) {
    const json& view = original.doc["bufferViews"][v];
    if (!view.contains("extensions") || !view["extensions"].contains(kExt)) continue;
    const json& e = view["extensions"][kExt];
    const size_t count = e["count"], stride = e["byteStride"], at = e.value("byteOffset", 0),
                 length = e["byteLength"];
    const std::string mode = e.value("mode", "ATTRIBUTES"), filter = e.value("filter", "NONE");
    std::vector<uint8_t> ref(count * stride);
    const uint8_t* src = original.bin.data() + at;
    int rc = mode == "ATTRIBUTES" ? meshopt_decodeVertexBuffer(ref.data(), count, stride, src, length)
             : mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(ref.data(), count, stride, src, length)
                                   : meshopt_decodeIndexSequence(ref.data(), count, stride, src, length);
    ASSERT_EQ(rc, 0) << "view " << v;
    if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(ref.data(), count, stride);
    if (filter == "QUATERNION") meshopt_decodeFilterQuat(ref.data(), count, stride);
    if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(ref.data(), count, stride);
    EXPECT_EQ(p.view(static_cast<int>(v)), ref) << "view " << v << " (" << mode << ", " << filter << ")";
    modes.insert(mode + "/" + filter);
    ++compared;
  }
  std::string seen;
  for (const auto& m : modes) seen += m + " ";
  std::printf("facecap: %d compressed views compared (%s)\n", compared, seen.c_str());
  EXPECT_EQ(compared, 9);  // every compressed view of the file, covering every filter
  EXPECT_EQ(seen,
            "ATTRIBUTES/EXPONENTIAL ATTRIBUTES/NONE ATTRIBUTES/OCTAHEDRAL ATTRIBUTES/QUATERNION "
            "TRIANGLES/NONE ");
}

}  // namespace
}  // namespace mimic::avatar
