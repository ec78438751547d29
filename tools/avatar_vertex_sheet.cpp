// For picking landmark vertices by hand (a sidecar file, or the hand-picked test data of
// tests/render/landmark_finder_test.cpp): renders an avatar frontally, as the automatic
// landmark finder does, and writes
//   <out>.png         the render, with a 50 px grid labelled in pixels;
//   <out>_crop.png    with "cx cy half" given: the square [cx-half, cx+half] x [cy-half, cy+half]
//                     enlarged to 800 px, each visible vertex of the skin meshes drawn as a dot
//                     with its "mesh/primitive/vertex" label.
// Usage: avatar_vertex_sheet <avatar.glb> <out> [cx cy half] [side=640]
// Needs an OpenGL context (EGL works without a display). Not built by default
// (cmake --build build --target avatar_vertex_sheet).
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avatar/model/gltf_loader.h"
#include "render/gl/avatar_renderer.h"
#include "render/gl/gl_context.h"
#include "render/gl/landmark_finder.h"

int main(int argc, char** argv) {
  using namespace mimic;
  if (argc < 3) {
    std::fprintf(stderr, "usage: avatar_vertex_sheet <avatar.glb> <out> [cx cy half] [side]\n");
    return 2;
  }
  auto model = avatar::loadGltf(argv[1]);
  if (!model) return std::fprintf(stderr, "%s\n", model.error().message.c_str()), 1;
  auto gl = render::GlContext::createHidden();
  if (!gl) return std::fprintf(stderr, "%s\n", gl.error().message.c_str()), 1;
  (*gl)->makeCurrent();
  const int side = argc > 6 ? std::atoi(argv[6]) : 640;
  render::RenderOptions options;  // as landmark_finder.cpp renders
  options.msaaSamples = 1;
  options.backgroundGradient = false;
  // MIMIC_FACE_ONLY=1: the face meshes only (what the finder's depth pass sees: no glasses).
  const char* faceOnly = std::getenv("MIMIC_FACE_ONLY");
  if (faceOnly && std::string(faceOnly) == "1") *model = render::faceOnlyModel(*model);
  auto renderer = render::AvatarRenderer::create(*model, {side, side}, options);
  if (!renderer) return std::fprintf(stderr, "%s\n", renderer.error().message.c_str()), 1;
  cv::Mat image = (*renderer)->render({}, {});
  const cv::Mat depth = (*renderer)->readDepth();
  const std::string out = argv[2];
  cv::Mat grid = image.clone();
  for (int p = 0; p < side; p += 50) {
    cv::line(grid, {p, 0}, {p, side}, {0, 255, 255}, 1);
    cv::line(grid, {0, p}, {side, p}, {0, 255, 255}, 1);
    cv::putText(grid, std::to_string(p), {p + 2, 12}, cv::FONT_HERSHEY_PLAIN, 0.8, {0, 255, 255});
    cv::putText(grid, std::to_string(p), {2, p + 12}, cv::FONT_HERSHEY_PLAIN, 0.8, {0, 255, 255});
  }
  cv::imwrite(out + ".png", grid);
  if (argc < 6) return 0;
  const float cx = std::atof(argv[3]), cy = std::atof(argv[4]), half = std::atof(argv[5]);
  const cv::Rect roi(static_cast<int>(cx - half), static_cast<int>(cy - half),
                     static_cast<int>(2 * half), static_cast<int>(2 * half));
  const cv::Rect clipped = roi & cv::Rect(0, 0, side, side);
  cv::Mat crop;
  cv::resize(image(clipped), crop, {800, 800 * clipped.height / clipped.width}, 0, 0,
             cv::INTER_CUBIC);
  const double scale = 800.0 / clipped.width;
  // MIMIC_ALL_VERTICES=1: hidden vertices too (e.g. on the silhouette, where the depth test of
  // a grazing surface is unreliable).
  const char* all = std::getenv("MIMIC_ALL_VERTICES");
  const bool allVertices = all && std::string(all) == "1";
  for (int m : render::skinMeshes(*model)) {
    const auto& prims = model->meshes[m].primitives;
    for (size_t p = 0; p < prims.size(); ++p)
      for (size_t v = 0; v < prims[p].vertexCount(); ++v) {
        const auto w = model->worldPosition({m, static_cast<int>(p), static_cast<uint32_t>(v)});
        const auto q = (*renderer)->project(w);
        const int px = static_cast<int>(q[0]), py = static_cast<int>(q[1]);
        if (!clipped.contains({px, py})) continue;
        // Visible: the vertex is (about) where the depth buffer's surface is.
        const auto surface = (*renderer)->unproject(q[0], q[1], depth.at<float>(py, px));
        const float dz = surface[2] - w[2];
        if (!allVertices &&
            std::abs(dz) >
                0.002f * (model->morphedMeshBounds().max[1] - model->morphedMeshBounds().min[1]) *
                    5)
          continue;
        const cv::Point at(static_cast<int>((q[0] - clipped.x) * scale),
                           static_cast<int>((q[1] - clipped.y) * scale));
        cv::circle(crop, at, 3, {0, 0, 255}, cv::FILLED);
        std::printf("%d/%zu/%zu at crop (%d, %d), render (%.1f, %.1f), world z %.4f\n", m, p, v,
                    at.x, at.y, q[0], q[1], w[2]);
        cv::putText(crop, std::to_string(m) + "/" + std::to_string(p) + "/" + std::to_string(v),
                    at + cv::Point(4, -3), cv::FONT_HERSHEY_PLAIN, 0.8, {0, 255, 0});
      }
  }
  cv::imwrite(out + "_crop.png", crop);
  return 0;
}
