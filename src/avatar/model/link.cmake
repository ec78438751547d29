# Extra links for src/avatar/model (include()d from src/avatar/CMakeLists.txt).
find_package(TinyGLTF REQUIRED)
find_package(meshoptimizer REQUIRED)
target_link_libraries(mimic_avatar PRIVATE TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer)
