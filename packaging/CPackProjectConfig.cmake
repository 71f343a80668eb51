# Read by cpack for each generator (CPACK_PROJECT_CONFIG_FILE).
# DEB: the Depends field from dpkg-shlibdeps on the programs. CPack's own
# CPACK_DEBIAN_PACKAGE_SHLIBDEPS runs `file` once per packaged file to find them, which
# takes many minutes on the ~6000 files of the tracker plugin's npm packages; only the
# programs are ELF files, so they are named here (CPACK_PERSONA_PROGRAMS).
if(CPACK_GENERATOR STREQUAL "DEB" AND NOT CPACK_DEBIAN_PACKAGE_DEPENDS)
  find_program(_persona_shlibdeps dpkg-shlibdeps)
  if(NOT _persona_shlibdeps)
    message(FATAL_ERROR "CPack DEB: dpkg-shlibdeps not found (Debian package dpkg-dev)")
  endif()
  set(_dir "${CPACK_PACKAGE_DIRECTORY}/_CPack_Packages/persona-shlibdeps")
  file(REMOVE_RECURSE "${_dir}")
  file(MAKE_DIRECTORY "${_dir}/debian")
  file(WRITE "${_dir}/debian/control" "")  # dpkg-shlibdeps wants one; it reads nothing of it
  set(_args)
  foreach(_program IN LISTS CPACK_PERSONA_PROGRAMS)
    if(EXISTS "${_program}")
      list(APPEND _args "-e${_program}")
    endif()
  endforeach()
  if(NOT _args)
    message(FATAL_ERROR "CPack DEB: none of ${CPACK_PERSONA_PROGRAMS} is built")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env LC_ALL=C ${_persona_shlibdeps} -O ${_args}
                  WORKING_DIRECTORY "${_dir}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                  ERROR_VARIABLE _err)
  file(REMOVE_RECURSE "${_dir}")
  if(NOT _rc EQUAL 0 OR NOT _out MATCHES "shlibs:Depends=([^\n]*)")
    message(FATAL_ERROR "CPack DEB: dpkg-shlibdeps failed (${_rc}): ${_err}")
  endif()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${CMAKE_MATCH_1}")
endif()
