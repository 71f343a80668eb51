# Dependency lookup, with the Debian 12 quirks described in docs/platform.md.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs videoio ml calib3d)
find_package(OpenMesh REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
# glTF writing (engine layer export): Debian builds tinygltf as a shared library.
find_package(TinyGLTF REQUIRED)

# Qt6 first: PCL's VTK import looks for Qt5 (for VTK::GUISupportQt), and Qt5 must not
# create the versionless Qt:: targets that Qt6 owns.
set(_persona_qt_components Core)
if(PERSONA_BUILD_STUDIO)
  list(APPEND _persona_qt_components Gui Widgets Sql)
endif()
if(PERSONA_BUILD_TESTS)
  list(APPEND _persona_qt_components Test)
endif()
find_package(Qt6 6.2 REQUIRED COMPONENTS ${_persona_qt_components})
set(QT_NO_CREATE_VERSIONLESS_TARGETS ON)

# PCL imports VTK, whose VTK::mpi target needs MPI's C target to exist.
find_package(MPI COMPONENTS C)
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search io)
# PCL_LIBRARIES names VTK::GUISupportQt (Qt5) whatever we ask for: never link it.
list(FILTER PCL_LIBRARIES EXCLUDE REGEX "^VTK::")
foreach(_pcl_target pcl_common pcl_kdtree pcl_search pcl_io)
  if(NOT TARGET ${_pcl_target})
    message(FATAL_ERROR "PCL target ${_pcl_target} not found")
  endif()
endforeach()
unset(QT_NO_CREATE_VERSIONLESS_TARGETS)
# pcl_io's imported target drags VTK's interface (GUISupportQt, hence Qt5) into whatever
# links it. The library itself needs only non-Qt VTK libraries at run time, so link its
# file directly, with PCL's include directories.
find_library(PERSONA_PCL_IO_LIBRARY NAMES pcl_io REQUIRED)
add_library(persona_pcl_io INTERFACE IMPORTED)
set_target_properties(persona_pcl_io PROPERTIES
  INTERFACE_LINK_LIBRARIES "${PERSONA_PCL_IO_LIBRARY};pcl_common"
  INTERFACE_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}")

