# persona-studio: Qt6 widgets + VTK views over the engine's public API.
# Never link VTK::GUISupportQt / RenderingQt (they pull Qt5 into a Qt6 process); VTK draws
# into a native child window instead (docs/platform.md).
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel FiltersCore RenderingCore
  RenderingOpenGL2 RenderingUI InteractionStyle)
find_package(Qt6 6.2 REQUIRED COMPONENTS Core Gui Widgets)

set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

set(_vtk_libs VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore
    VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingUI VTK::InteractionStyle)

# The studio's logic without widgets, as 3D Slicer splits its modules: the review session,
# the task runner, the scan table's data, the user's name and the text of an edit. Qt6::Core
# and the engine only, so a test, a script or another front end (Persona curation, preview)
# can drive it without a display.
add_library(persona_studio_logic STATIC
  src/point_ref.h
  src/task_runner.h src/task_runner.cpp
  src/user_name.h src/user_name.cpp
  src/edit_text.h src/edit_text.cpp
  src/review_session.h src/review_session.cpp
  src/scan_table_model.h src/scan_table_model.cpp)
# Persona curation's logic (its own line, to keep merges easy).
target_sources(persona_studio_logic PRIVATE src/curation_session.h src/curation_session.cpp)
target_include_directories(persona_studio_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(persona_studio_logic PUBLIC persona_workspace Qt6::Core)
# Preview mode: its session (inputs, frame, driver, play state) and the decode-ahead frames.
target_sources(persona_studio_logic PRIVATE
  src/video_frames.h src/video_frames.cpp src/preview_session.h src/preview_session.cpp)
target_link_libraries(persona_studio_logic PUBLIC persona_avatar)
# The pipeline's jobs and the Training view's data (train, neutral, build, drive; the engine's
# figures and projections).
target_sources(persona_studio_logic PRIVATE
  src/pipeline.h src/pipeline.cpp
  src/training_data.h src/training_data.cpp)
target_link_libraries(persona_studio_logic PUBLIC persona_persona)
# Landmark correction on a track's video frames (issue 11 item 6).
target_sources(persona_studio_logic PRIVATE src/file_lookup.h src/guarded.h
  src/track_correction_session.h src/track_correction_session.cpp)
persona_warnings(persona_studio_logic)

# The widgets: everything but main(); the application and the GUI tests link the same.
add_library(persona_studio_lib STATIC
  src/edit_command.h src/edit_command.cpp
  src/scan_table_colours.h src/scan_table_colours.cpp
  src/scan_browser.h src/scan_browser.cpp
  src/scene_view.h src/scene_view.cpp
  src/photo_view.h src/photo_view.cpp
  src/photo_points.h src/scan_photo_points.h src/scan_photo_points.cpp
  src/track_photo_points.h src/track_photo_points.cpp src/track_mode.h src/track_mode.cpp
  src/depth_ramp.h src/depth_bar.h src/depth_bar.cpp
  src/view_actions.h src/view_actions.cpp
  src/workspace_history.h src/workspace_history.cpp
  src/history_panel.h src/history_panel.cpp
  src/review_panel.h src/review_panel.cpp
  src/log_panel.h src/log_panel.cpp
  src/progress_panel.h src/progress_panel.cpp
  src/workspace_dialog.h src/workspace_dialog.cpp
  src/help_dialog.h src/help_dialog.cpp
  src/mode_tabs.h src/mode_tabs.cpp
  src/main_window.h src/main_window.cpp
  src/vtk_native.h src/vtk_native.cpp
  src/preview_panes.h src/preview_panes.cpp src/preview_mode.h src/preview_mode.cpp
  studio.qrc)
# The Pipeline dock and menu, and the Training mode (its charts are Qt Charts).
find_package(Qt6 6.2 REQUIRED COMPONENTS Charts)
target_sources(persona_studio_lib PRIVATE
  src/pipeline_panel.h src/pipeline_panel.cpp
  src/face_picker.h src/face_picker.cpp
  src/training_mode.h src/training_mode.cpp)
target_link_libraries(persona_studio_lib PUBLIC Qt6::Charts)
target_include_directories(persona_studio_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(persona_studio_lib PUBLIC persona_studio_logic Qt6::Core Qt6::Gui Qt6::Widgets
                      PRIVATE ${_vtk_libs})
persona_warnings(persona_studio_lib)
# The Persona mode (curation).
target_sources(persona_studio_lib PRIVATE src/actor_frames.h src/actor_frames.cpp
  src/mask_view.h src/mask_view.cpp src/curation_mode.h src/curation_mode.cpp src/show_watcher.h)
vtk_module_autoinit(TARGETS persona_studio_lib MODULES ${_vtk_libs})

add_executable(persona-studio src/main.cpp)
target_link_libraries(persona-studio PRIVATE persona_studio_lib)
persona_warnings(persona-studio)
vtk_module_autoinit(TARGETS persona-studio MODULES ${_vtk_libs})
include(GNUInstallDirs)
install(TARGETS persona-studio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
