#include "analysis/person_model/person_model.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "core/atomic_file.h"

namespace mimic::analysis {
namespace {

constexpr char kMagic[8] = {'M', 'I', 'M', 'I', 'C', 'P', 'M', '\0'};
constexpr size_t kHeaderSize = 8 + 4 + 8 + 4;

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void bytes(const void* data, size_t n) {
    const char* p = static_cast<const char*>(data);
    buf_.insert(buf_.end(), p, p + n);
  }
  void str(const std::string& s) {
    pod<uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  template <class M>
  void mat(const M& m) {
    pod<int64_t>(m.rows());
    pod<int64_t>(m.cols());
    bytes(m.data(), sizeof(typename M::Scalar) * m.size());
  }
  template <class T>
  void podVec(const std::vector<T>& v) {
    pod<uint64_t>(v.size());
    bytes(v.data(), sizeof(T) * v.size());
  }
  void pca(const Pca& p) {
    mat(p.mean);
    mat(p.modes);
    mat(p.variances);
    pod(p.totalVariance);
  }
  std::vector<char>& buffer() { return buf_; }

 private:
  std::vector<char> buf_;
};

// Reads the payload; the first failure is kept and later reads return zeros.
class Reader {
 public:
  Reader(const char* data, size_t size) : p_(data), end_(data + size) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  template <class T>
  T pod(const char* what) {
    T v{};
    if (!take(&v, sizeof(T), what)) return T{};
    return v;
  }
  std::string str(const char* what) {
    uint64_t n = pod<uint64_t>(what);
    if (!ok() || n > remaining()) return fail(what), std::string();
    std::string s(p_, p_ + n);
    p_ += n;
    return s;
  }
  template <class M>
  M mat(const char* what) {
    int64_t r = pod<int64_t>(what), c = pod<int64_t>(what);
    if (!ok()) return M();
    if (r < 0 || c < 0 || (M::RowsAtCompileTime == 1 && r != 1) ||
        (M::ColsAtCompileTime == 1 && c != 1) ||
        (r > 0 && static_cast<uint64_t>(c) > remaining() / sizeof(typename M::Scalar) / r)) {
      fail(what);
      return M();
    }
    M m(r, c);
    take(m.data(), sizeof(typename M::Scalar) * r * c, what);
    return m;
  }
  template <class T>
  std::vector<T> podVec(const char* what) {
    uint64_t n = pod<uint64_t>(what);
    if (!ok() || n > remaining() / sizeof(T)) return fail(what), std::vector<T>();
    std::vector<T> v(n);
    take(v.data(), sizeof(T) * n, what);
    return v;
  }
  Pca pca(const char* what) {
    Pca p;
    p.mean = mat<Eigen::VectorXf>(what);
    p.modes = mat<Eigen::MatrixXf>(what);
    p.variances = mat<Eigen::VectorXf>(what);
    p.totalVariance = pod<float>(what);
    if (ok() && (p.modes.rows() != p.mean.size() || p.modes.cols() != p.variances.size()))
      fail(what);
    return p;
  }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  void fail(const char* what) {
    if (error_.empty()) error_ = std::string(what) + " out of range";
  }

 private:
  bool take(void* out, size_t n, const char* what) {
    if (!ok() || n > remaining()) {
      fail(what);
      return false;
    }
    if (n != 0) std::memcpy(out, p_, n);  // an empty matrix has no buffer (data() is null)
    p_ += n;
    return true;
  }
  const char* p_;
  const char* end_;
  std::string error_;
};

void writePayload(Writer& w, const PersonModel& m) {
  w.str(m.sourceVideo);
  w.pod<int32_t>(m.framesRead);
  w.podVec(m.corpusSeq);
  // AAM
  const AamModelData& a = m.aam;
  w.pca(a.shape);
  w.pca(a.texture);
  w.pca(a.appearance);
  w.pod(a.shapeWeight);
  w.podVec(a.triangles);
  w.pod<int32_t>(a.frameSize.width);
  w.pod<int32_t>(a.frameSize.height);
  w.pod(a.frameScale);
  w.pod(a.frameOffset.x);
  w.pod(a.frameOffset.y);
  w.pod(a.intensityMean);
  w.pod(a.intensityStd);
  w.pod<int32_t>(a.numTrainingSamples);
  w.mat(m.corpus);
  // Dominant directions
  const DominantDirections& d = m.directions;
  w.pod<int32_t>(d.neutralIndex);
  w.mat(d.neutral);
  w.mat(d.directions);
  w.mat(d.weights);
  w.podVec(d.representative);
  w.podVec(d.hullVertices);
  // Manifold
  const SimplexFanData& f = m.manifold;
  w.pod<int32_t>(f.dimension);
  w.mat(f.neutral);
  w.mat(f.directions);
  w.mat(f.simplices);
  w.mat(f.embedding);
  w.podVec(f.cyclicOrder);
  w.pod(f.embeddingCost);
  // Dimensionality study
  w.pod<uint64_t>(m.dimensionality.size());
  for (const DimensionalityRow& r : m.dimensionality) {
    w.pod<int32_t>(r.dimension);
    w.pod<uint8_t>(r.available ? 1 : 0);
    w.str(r.reason);
    w.pod<int32_t>(r.numSimplices);
    w.pod(r.meanError);
    w.pod(r.p98Error);
  }
  // Reduced database
  w.podVec(m.reducedDatabase.frames);
  w.podVec(m.reducedDatabase.steps);
  // Control map
  w.mat(m.controlMap.centres);
  w.mat(m.controlMap.weights);
  w.mat(m.controlMap.affine);
  w.pod(m.controlMap.lambda);
  w.pod<uint64_t>(m.labels.size());
  for (const std::string& s : m.labels) w.str(s);
  w.mat(m.poseToAppearance);
  w.pod(m.poseMean.x());
  w.pod(m.poseMean.y());
  w.str(m.motionDynamics);
  w.mat(m.shape3d.mean);
  w.mat(m.shape3d.modes);
  w.mat(m.shape3d.variances);
  w.pod<uint8_t>(m.poseFree ? 1 : 0);
  w.pod(m.fitGate);
  w.pod(m.fitResidualMedian);
}

PersonModel readPayload(Reader& r, uint32_t version) {
  PersonModel m;
  m.sourceVideo = r.str("source video name");
  m.framesRead = r.pod<int32_t>("frame count");
  m.corpusSeq = r.podVec<int64_t>("corpus frame list");
  AamModelData& a = m.aam;
  a.shape = r.pca("shape PCA");
  a.texture = r.pca("texture PCA");
  a.appearance = r.pca("appearance PCA");
  a.shapeWeight = r.pod<float>("shape weight");
  a.triangles = r.podVec<std::array<int, 3>>("triangle list");
  a.frameSize.width = r.pod<int32_t>("frame size");
  a.frameSize.height = r.pod<int32_t>("frame size");
  a.frameScale = r.pod<float>("frame scale");
  a.frameOffset.x = r.pod<float>("frame offset");
  a.frameOffset.y = r.pod<float>("frame offset");
  a.intensityMean = r.pod<float>("intensity mean");
  a.intensityStd = r.pod<float>("intensity std");
  a.numTrainingSamples = r.pod<int32_t>("training sample count");
  m.corpus = r.mat<Eigen::MatrixXf>("corpus matrix");
  DominantDirections& d = m.directions;
  d.neutralIndex = r.pod<int32_t>("neutral index");
  d.neutral = r.mat<Eigen::VectorXf>("neutral vector");
  d.directions = r.mat<Eigen::MatrixXf>("direction matrix");
  d.weights = r.mat<Eigen::VectorXf>("direction weights");
  d.representative = r.podVec<int>("direction representatives");
  d.hullVertices = r.podVec<int>("hull vertex list");
  SimplexFanData& f = m.manifold;
  f.dimension = r.pod<int32_t>("manifold dimension");
  f.neutral = r.mat<Eigen::VectorXf>("manifold neutral");
  f.directions = r.mat<Eigen::MatrixXf>("manifold directions");
  f.simplices = r.mat<Eigen::MatrixXi>("manifold simplices");
  f.embedding = r.mat<Eigen::MatrixXf>("manifold embedding");
  f.cyclicOrder = r.podVec<int>("manifold cyclic order");
  f.embeddingCost = r.pod<double>("manifold embedding cost");
  uint64_t rows = r.pod<uint64_t>("dimensionality table");
  if (rows > 64) r.fail("dimensionality table");
  for (uint64_t i = 0; r.ok() && i < rows; ++i) {
    DimensionalityRow row;
    row.dimension = r.pod<int32_t>("dimensionality table");
    row.available = r.pod<uint8_t>("dimensionality table") != 0;
    row.reason = r.str("dimensionality table");
    row.numSimplices = r.pod<int32_t>("dimensionality table");
    row.meanError = r.pod<double>("dimensionality table");
    row.p98Error = r.pod<double>("dimensionality table");
    m.dimensionality.push_back(std::move(row));
  }
  m.reducedDatabase.frames = r.podVec<int>("reduced database");
  m.reducedDatabase.steps = r.podVec<ReducedDatabaseStep>("reduced database");
  m.controlMap.centres = r.mat<Eigen::MatrixXf>("control map");
  m.controlMap.weights = r.mat<Eigen::MatrixXf>("control map");
  m.controlMap.affine = r.mat<Eigen::MatrixXf>("control map");
  m.controlMap.lambda = r.pod<float>("control map");
  uint64_t labels = r.pod<uint64_t>("label list");
  if (labels > r.remaining()) r.fail("label list");
  for (uint64_t i = 0; r.ok() && i < labels; ++i) m.labels.push_back(r.str("label list"));
  m.poseToAppearance = r.mat<Eigen::MatrixXf>("pose component");
  m.poseMean.x() = r.pod<float>("pose mean");
  m.poseMean.y() = r.pod<float>("pose mean");
  if (version >= 3) m.motionDynamics = r.str("motion dynamics");
  if (version >= 4) {
    m.shape3d.mean = r.mat<Eigen::VectorXf>("3D shape model");
    m.shape3d.modes = r.mat<Eigen::MatrixXf>("3D shape model");
    m.shape3d.variances = r.mat<Eigen::VectorXf>("3D shape model");
    m.poseFree = r.pod<uint8_t>("pose-free flag") != 0;
    m.fitGate = r.pod<float>("fit gate");
    m.fitResidualMedian = r.pod<float>("fit residual");
    const auto& s3 = m.shape3d;
    if (r.ok() && s3.mean.size() != 0 &&
        (s3.mean.size() != 3 * kNumLandmarks || s3.modes.rows() != s3.mean.size() ||
         s3.modes.cols() != s3.variances.size()))
      r.fail("3D shape model");
    if (r.ok() && s3.mean.size() != 0 && !(m.fitGate > 0)) r.fail("fit gate");
  }
  if (r.ok() && r.remaining() != 0) r.fail("payload length");
  // Cross-field consistency a model user relies on.
  const int64_t na = a.appearance.numModes();
  if (r.ok() && (m.corpus.rows() != na || d.directions.rows() != na ||
                 static_cast<size_t>(m.corpus.cols()) != m.corpusSeq.size()))
    r.fail("corpus dimensions");
  if (r.ok() && (d.neutralIndex < 0 || d.neutralIndex >= m.corpus.cols()))
    r.fail("neutral index");
  if (r.ok() && m.poseToAppearance.size() != 0 &&
      (m.poseToAppearance.rows() != na || m.poseToAppearance.cols() != 2))
    r.fail("pose component");
  return m;
}

}  // namespace

uint32_t fnv1a32(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 16777619u;
  }
  return h;
}

core::Result<void> savePersonModel(const PersonModel& model, const std::string& path) {
  Writer payload;
  writePayload(payload, model);
  const std::vector<char>& body = payload.buffer();
  Writer header;
  header.bytes(kMagic, sizeof(kMagic));
  header.pod<uint32_t>(kPersonModelVersion);
  header.pod<uint64_t>(body.size());
  header.pod<uint32_t>(fnv1a32(body.data(), body.size()));

  auto file = core::AtomicFile::open(path);
  if (!file) return std::unexpected(file.error());
  if (auto w = file->write({header.buffer().data(), header.buffer().size()}); !w) return w;
  if (auto w = file->write({body.data(), body.size()}); !w) return w;
  return file->commit();
}

core::Result<PersonModel> loadPersonModel(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return core::fail(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail(path + ": cannot open: " + std::strerror(errno));
  std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < sizeof(kMagic) || std::memcmp(file.data(), kMagic, sizeof(kMagic)) != 0)
    return core::fail(path + ": not a person model (bad magic)");
  if (file.size() < kHeaderSize)
    return core::fail(path + ": truncated (header incomplete, file has " +
                      std::to_string(file.size()) + " bytes)");
  uint32_t version, checksum;
  uint64_t size;
  std::memcpy(&version, file.data() + 8, 4);
  std::memcpy(&size, file.data() + 12, 8);
  std::memcpy(&checksum, file.data() + 20, 4);
  if (version < kOldestPersonModelVersion || version > kPersonModelVersion)
    return core::fail(path + ": unsupported person model version " + std::to_string(version) +
                      " (expected " + std::to_string(kOldestPersonModelVersion) + " to " +
                      std::to_string(kPersonModelVersion) + ")");
  const size_t have = file.size() - kHeaderSize;
  if (size > have)
    return core::fail(path + ": truncated (header says " + std::to_string(size) +
                      " payload bytes, file has " + std::to_string(have) + ")");
  if (size < have)
    return core::fail(path + ": corrupt (" + std::to_string(have - size) +
                      " bytes after the payload)");
  const char* body = file.data() + kHeaderSize;
  if (fnv1a32(body, have) != checksum) return core::fail(path + ": corrupt (checksum mismatch)");
  Reader reader(body, have);
  PersonModel model = readPayload(reader, version);
  if (!reader.ok()) return core::fail(path + ": corrupt (" + reader.error() + ")");
  return model;
}

}  // namespace mimic::analysis
