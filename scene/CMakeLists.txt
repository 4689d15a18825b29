# scene: worlds (SDF, our YAML), meshes (assimp + stb), generated plants, built-in scenarios, ground truth.
fruitcover_add_library(scene
  SOURCES src/texture.cpp src/mesh.cpp src/mesh_io.cpp src/scene.cpp src/sdf_loader.cpp src/ground_truth.cpp
          src/plant_generator.cpp src/plant_params.cpp src/scenarios.cpp
  DEPS fruitcover::core
  PRIVATE_DEPS assimp::assimp tinyxml2::tinyxml2 PkgConfig::STB)
# Every executable exports our replacement of assimp's assertion handler, so that libassimp's
# calls reach it (src/mesh_io.cpp says why).
target_link_options(fruitcover_scene INTERFACE "LINKER:--export-dynamic-symbol=_ZN6Assimp17aiAssertViolationEPKcS1_i")

fruitcover_add_test(scene_tests
  SOURCES test/mesh_test.cpp test/sdf_loader_test.cpp test/ground_truth_test.cpp test/plant_generator_test.cpp
          test/scenarios_test.cpp
  DEPS fruitcover::scene)
