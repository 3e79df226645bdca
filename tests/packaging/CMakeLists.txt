# @brief Packaging tests (label packaging): the install tree of this build for the prefix /usr (the
# package's layout) and for /usr/local (the default), and the Debian package made by cpack. They
# install the build tree as it is (DESTDIR staging folders under this folder, nothing outside):
# run them after a full build, not during one. check_install.py / check_deb.py say what is checked.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The executables the install must hold: every evfuse-* of services/ and the evfuse CLI.
set(evfuse_binaries evfuse)
get_property(service_dirs DIRECTORY ${PROJECT_SOURCE_DIR}/services PROPERTY SUBDIRECTORIES)
foreach(dir IN LISTS service_dirs)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE" AND target MATCHES "^evfuse-")
      list(APPEND evfuse_binaries ${target})
    endif()
  endforeach()
endforeach()
list(JOIN evfuse_binaries "," evfuse_binaries_arg)

foreach(prefix IN ITEMS /usr /usr/local)
  string(REPLACE "/" "_" suffix ${prefix})
  add_test(NAME packaging.install${suffix}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py
                   --install ${PROJECT_BINARY_DIR} --cmake ${CMAKE_COMMAND} --prefix ${prefix}
                   --tree ${CMAKE_CURRENT_BINARY_DIR}/stage${suffix}
                   --source ${PROJECT_SOURCE_DIR} --binaries ${evfuse_binaries_arg})
  set_tests_properties(packaging.install${suffix} PROPERTIES LABELS packaging TIMEOUT 300)
endforeach()

add_test(NAME packaging.deb
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.py
                 --build ${PROJECT_BINARY_DIR} --cpack ${CMAKE_CPACK_COMMAND}
                 --out ${CMAKE_CURRENT_BINARY_DIR}/deb --source ${PROJECT_SOURCE_DIR}
                 --binaries ${evfuse_binaries_arg} --version ${PROJECT_VERSION}
                 --configured-prefix ${CMAKE_INSTALL_PREFIX})
set_tests_properties(packaging.deb PROPERTIES LABELS packaging TIMEOUT 900)

# The same install into a real prefix (no DESTDIR) in this folder, then every unit's ExecStartPre:
# the services' own --check-config on the installed configs, models and profiles.
add_test(NAME packaging.install_check_config
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py --live
                 --install ${PROJECT_BINARY_DIR} --cmake ${CMAKE_COMMAND}
                 --prefix ${CMAKE_CURRENT_BINARY_DIR}/live_prefix
                 --source ${PROJECT_SOURCE_DIR} --binaries ${evfuse_binaries_arg})
set_tests_properties(packaging.install_check_config PROPERTIES LABELS packaging TIMEOUT 300)
