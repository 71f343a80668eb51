# Installation layout (GNU, under CMAKE_INSTALL_PREFIX) and the Debian package.
#   bin/persona, bin/persona-studio                  (install rules next to their targets)
#   share/persona/plugins/<name>/                    tracker plugins, with their npm packages
#   share/persona/masks/                             the standard control mask and mean face
#   share/applications/persona-studio.desktop, share/icons/hicolor/.../persona-studio.*,
#   share/mime/packages/persona-studio.xml           desktop integration (studio builds)
#   share/doc/persona-studio/                        README and docs/
# The engine's standard data is compiled in (persona::resource()); the installed persona
# finds its plugins at <exe>/../share/persona/plugins (engine/src/track/plugin.cpp).
include(GNUInstallDirs)

set(PERSONA_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/persona)
# Named after the package (Debian: /usr/share/doc/<package>), not the CMake project.
set(PERSONA_INSTALL_DOCDIR ${CMAKE_INSTALL_DATAROOTDIR}/doc/persona-studio)

# Every plugins/<name>/ with a plugin.json. A plugin with a package-lock.json runs on its
# npm packages: they are installed with it (an offline machine can track), so its
# node_modules must have been made with `npm ci` (packaging/build.sh does) before
# installing. Source maps, TypeScript declarations and bundle reports are never loaded by
# Node and are left out (about 230 of the face-api plugin's 330 MB).
file(GLOB _persona_plugin_manifests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/*/plugin.json)
foreach(_manifest IN LISTS _persona_plugin_manifests)
  get_filename_component(_dir ${_manifest} DIRECTORY)
  get_filename_component(_name ${_dir} NAME)
  if(EXISTS ${_dir}/package-lock.json)
    install(CODE "
      if(NOT EXISTS \"${_dir}/node_modules/.package-lock.json\")
        message(FATAL_ERROR \"plugin ${_name}: ${_dir}/node_modules is missing; run \"
                            \"'npm ci' there (packaging/build.sh does) before installing\")
      endif()")
  endif()
  install(DIRECTORY ${_dir}/ DESTINATION ${PERSONA_INSTALL_DATADIR}/plugins/${_name}
          USE_SOURCE_PERMISSIONS
          PATTERN "*.map" EXCLUDE
          PATTERN "*.ts" EXCLUDE
          PATTERN "*.tsbuildinfo" EXCLUDE
          PATTERN "*.min.js.html" EXCLUDE
          PATTERN ".git*" EXCLUDE)
endforeach()
# Code the bundled plugins share (the protocol's framing): plugins/lib/, next to them.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/plugins/lib/ DESTINATION ${PERSONA_INSTALL_DATADIR}/plugins/lib)

install(FILES ${PROJECT_SOURCE_DIR}/resources/masks/README.md
              ${PROJECT_SOURCE_DIR}/resources/masks/standard_mask.obj
              ${PROJECT_SOURCE_DIR}/resources/masks/standard_mask.json
              ${PROJECT_SOURCE_DIR}/resources/masks/mean_face_ibug68.txt
        DESTINATION ${PERSONA_INSTALL_DATADIR}/masks)
# The default avatar, found by the engine at <prefix>/share/persona/avatars/.
install(FILES ${PROJECT_SOURCE_DIR}/resources/avatars/README.md
              ${PROJECT_SOURCE_DIR}/resources/avatars/default.ply
              ${PROJECT_SOURCE_DIR}/resources/avatars/default.binding.json
        DESTINATION ${PERSONA_INSTALL_DATADIR}/avatars)

if(TARGET persona-studio)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/persona-studio.desktop
          DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/persona-studio.png
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/128x128/apps)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/persona-studio.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/persona-studio-mime.xml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages RENAME persona-studio.xml)
endif()

install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${PERSONA_INSTALL_DOCDIR})
if(EXISTS ${PROJECT_SOURCE_DIR}/docs)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${PERSONA_INSTALL_DOCDIR}/docs)
endif()

# ---------------------------------------------------------------------------- CPack (.deb)
# `cpack --config build/CPackConfig.cmake` writes build/persona-studio_<version>_<arch>.deb
# (packaging/check-deb.sh builds and tries it).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME persona-studio)
set(CPACK_PACKAGE_VENDOR "Persona Studio")
# The maintainer is the project's commit identity; a distributor sets their own.
set(PERSONA_PACKAGE_MAINTAINER
    "Persona Studio maintainers <maintainers@users.noreply.personastudio.example>"
    CACHE STRING "Maintainer field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${PERSONA_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The summary line comes first (CPack prepends it); paragraphs are one line each.
if(TARGET persona-studio)
  set(_persona_studio_part ", the persona-studio review workstation (Qt 6 and VTK)")
endif()
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Persona Studio learns how an actor performs each facial action from 3D FACS scans \
and ordinary video, and drives an avatar from anyone else's video so that it moves the way \
the actor does.\n\n\
This package holds the persona command-line tool (synthetic scan database, \
preprocessing, training, classification, landmark tracking of videos)${_persona_studio_part} \
and the face-api and human tracker plugins with their JavaScript packages, which run on Node.js.")
# Depends: dpkg-shlibdeps on the programs (packaging/CPackProjectConfig.cmake); Node.js
# runs the tracker plugin, which only `persona track` needs.
set(CPACK_PERSONA_PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/persona)
if(TARGET persona-studio)
  list(APPEND CPACK_PERSONA_PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/persona-studio)
endif()
# The engine modules (lib/persona/*.so, loaded on first use) bring OpenCV videoio and PCL io:
# the programs no longer link them, so the modules are scanned too.
foreach(_module persona_video persona_cloud)
  list(APPEND CPACK_PERSONA_PROGRAMS ${CMAKE_LIBRARY_OUTPUT_DIRECTORY}/lib${_module}.so)
endforeach()
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_SOURCE_DIR}/CPackProjectConfig.cmake)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "nodejs (>= 18)")
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
include(CPack)
