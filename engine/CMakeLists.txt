# The engine: one static library per layer, lowest first. A layer names only layers
# before it in DEPENDS (docs/architecture.md). No Qt and no VTK here.
configure_file(include/persona/core/version.h.in
               ${PROJECT_BINARY_DIR}/engine/include/persona/core/version.h @ONLY)

persona_add_engine_library(core
  SOURCES src/core/error.cpp src/core/progress.cpp src/core/files.cpp src/core/random.cpp
          src/core/parallel.cpp src/core/landmarks.cpp src/core/pts.cpp src/core/text.cpp
          src/core/classes.cpp src/core/image.cpp src/core/module.cpp
  PRIVATE_LIBS persona_resources_data TBB::tbb PNG::PNG JPEG::JPEG ZLIB::ZLIB ${CMAKE_DL_LIBS}
  PUBLIC_LIBS Threads::Threads)
# Modules found beside the programs of the build tree (core/module.h).
target_compile_definitions(persona_core PRIVATE PERSONA_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}")

# Heavy libraries that only some commands need live in modules loaded on first use
# (core/module.h), so that no start of a program pays for them: OpenCV videoio (FFmpeg,
# GStreamer) and PCL's writers (VTK). Installed to <prefix>/lib/persona.
function(persona_add_engine_module name source)
  add_library(persona_${name} MODULE ${source})
  target_include_directories(persona_${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/include
                             ${PROJECT_SOURCE_DIR}/engine/src)
  target_link_libraries(persona_${name} PRIVATE ${ARGN})
  set_target_properties(persona_${name} PROPERTIES CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON)
  persona_warnings(persona_${name})
  install(TARGETS persona_${name} LIBRARY DESTINATION lib/persona)
endfunction()
persona_add_engine_module(video src/track/video_module.cpp opencv_core opencv_imgproc opencv_videoio)
persona_add_engine_module(cloud src/io/cloud_module.cpp pcl_common persona_pcl_io)

persona_add_engine_library(geometry
  SOURCES src/geometry/procrustes.cpp src/geometry/hausdorff.cpp src/geometry/raster.cpp
          src/geometry/surface.cpp
  DEPENDS core)

persona_add_engine_library(scan
  SOURCES src/scan/bosphorus.cpp
          src/scan/depth_map.cpp src/scan/contour.cpp
  DEPENDS geometry
  PRIVATE_LIBS opencv_core opencv_imgproc pcl_common pcl_kdtree pcl_search)

persona_add_engine_library(mask
  SOURCES src/mask/mask_topology.cpp
  DEPENDS scan
  PRIVATE_LIBS OpenMeshCore opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
persona_add_engine_library(track
  SOURCES src/track/track.cpp src/track/importers.cpp src/track/filter.cpp
          src/track/plugin.cpp src/track/follow.cpp src/track/overlay.cpp
          src/track/video_writer.cpp src/track/scan_landmarks.cpp src/track/border.cpp
          src/track/track_video.cpp src/track/corrections.cpp src/track/calibration.cpp
  DEPENDS geometry scan
  PRIVATE_LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
add_dependencies(persona_track persona_video)
target_compile_definitions(persona_track PRIVATE
  PERSONA_SOURCE_PLUGINS_DIR="${PROJECT_SOURCE_DIR}/plugins"
  PERSONA_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}")

persona_add_engine_library(prep
  SOURCES src/prep/work_folder.cpp
          src/prep/preprocessor.cpp
  DEPENDS mask
  PRIVATE_LIBS nlohmann_json::nlohmann_json)

persona_add_engine_library(learn
  SOURCES src/learn/components.cpp src/learn/features.cpp src/learn/classifier.cpp
          src/learn/model.cpp src/learn/training.cpp src/learn/report.cpp
          src/learn/synthetic.cpp src/learn/augment.cpp src/learn/pose.cpp src/learn/shape_from_motion.cpp
          src/learn/train_work.cpp
  DEPENDS prep
  PRIVATE_LIBS opencv_core opencv_ml opencv_calib3d nlohmann_json::nlohmann_json)

persona_add_engine_library(synth
  SOURCES src/synth/face_rig.cpp src/synth/actions.cpp src/synth/render.cpp src/synth/generator.cpp
          src/synth/subject.cpp src/synth/performance.cpp src/synth/head_mesh.cpp
  DEPENDS prep track
  PRIVATE_LIBS nlohmann_json::nlohmann_json)

# Stage 2 and 3 of the method: building an actor's Persona from a track, pruning it, and
# driving it from a user's track (keyframes), and evaluating it on synthetic
# performances (their truth files come from synth).
persona_add_engine_library(persona
  SOURCES src/persona/persona.cpp src/persona/analysis.cpp src/persona/build.cpp src/persona/neutral.cpp
          src/persona/classify_track.cpp
          src/persona/drive.cpp src/persona/evaluate.cpp src/persona/curate.cpp
          src/persona/pipeline.cpp
  DEPENDS learn track synth
  PRIVATE_LIBS nlohmann_json::nlohmann_json)

# The studio's store: scan corrections and Persona curation edits (it replays them through
# persona/curate.h, hence after the persona layer).
persona_add_engine_library(workspace
  SOURCES src/workspace/workspace.cpp src/workspace/scan_view.cpp src/workspace/review_listing.cpp
  DEPENDS prep persona
  PRIVATE_LIBS SQLite::SQLite3 pcl_common pcl_kdtree opencv_core opencv_imgproc)

# Exports of keyframes for animation tools: glTF 2.0 scenes of a mesh driven by the control
# mask (tinygltf, Debian's shared library) and MPEG-4 FAP files. Meshes come through the
# MeshDeformer interface, so this layer needs no avatar code.
persona_add_engine_library(export
  SOURCES src/export/gltf.cpp src/export/mesh_deformer.cpp src/export/keyframe_export.cpp
          src/export/fap.cpp
  DEPENDS persona
  PRIVATE_LIBS TinyGLTF::TinyGLTF)

# Avatars: a triangle mesh bound to the control mask, deformed by masks (radial basis
# functions), rendered through the one software renderer (persona/geometry/raster.h); the
# default avatar is made from the generator's parametric face (synth); the preview video of
# a drive (persona) is drawn here.
persona_add_engine_library(avatar
  SOURCES src/avatar/avatar.cpp src/avatar/deformer.cpp src/avatar/render.cpp
          src/avatar/default_avatar.cpp src/avatar/preview.cpp src/avatar/mesh_deformer.cpp
          src/avatar/gltf_avatar.cpp src/avatar/rbf.cpp
  DEPENDS persona export
  PRIVATE_LIBS OpenMeshCore nlohmann_json::nlohmann_json opencv_core opencv_imgproc
               TinyGLTF::TinyGLTF)
target_compile_definitions(persona_avatar PRIVATE
  PERSONA_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
  PERSONA_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}")

# Point-cloud export through PCL's writers, in the module persona_cloud (pcl_io: its VTK
# libraries come in at link time only, none of their headers).
persona_add_engine_library(io
  SOURCES src/io/cloud_export.cpp
  DEPENDS scan)
add_dependencies(persona_io persona_cloud)

add_subdirectory(cli)

