# @brief Install rules of evfuse (included from the top-level CMakeLists.txt). With the prefix /usr:
#   /usr/bin/evfuse, /usr/bin/evfuse-*           (install(TARGETS) in services/ and tools/)
#   /etc/evfuse/config/*.yaml, /etc/evfuse/dds/*  (the YAMLs' ../dds/ stays relative)
#   /usr/share/evfuse/models/*                    (the installed YAMLs name them absolutely)
#   /lib/systemd/system/evfuse*.{service,target}  (the distribution's systemdsystemunitdir)
#   /usr/lib/sysusers.d/evfuse.conf               (the system user evfuse of User=evfuse)
#   /usr/share/doc/evfuse/README.md
# and writable state in /var/lib/evfuse (StateDirectory=evfuse). Other prefixes P: P/bin,
# P/etc/evfuse (/etc/opt/X/evfuse for /opt/X), P/share/evfuse/models, P/lib/systemd/system,
# P/lib/sysusers.d. Units, configs and the sysusers file are generated at install time by
# install_runtime.cmake for the install-time prefix (`cmake --install build --prefix P`).

set(EVFUSE_SYSTEMD_UNIT_DIR "" CACHE PATH
    "Absolute folder for the systemd units; empty = systemd's folder for the install prefix")
# The distribution's folders for the prefix /usr (Debian: /lib/systemd/system; Fedora: /usr/lib/...).
set(EVFUSE_SYSTEMD_UNIT_DIR_USR /lib/systemd/system)
set(EVFUSE_SYSUSERS_DIR_USR /usr/lib/sysusers.d)
if(PKG_CONFIG_FOUND)
  pkg_get_variable(_evfuse_unitdir systemd systemdsystemunitdir)
  pkg_get_variable(_evfuse_sysusersdir systemd sysusersdir)
  if(_evfuse_unitdir)
    set(EVFUSE_SYSTEMD_UNIT_DIR_USR ${_evfuse_unitdir})
  endif()
  if(_evfuse_sysusersdir)
    set(EVFUSE_SYSUSERS_DIR_USR ${_evfuse_sysusersdir})
  endif()
endif()

include(${CMAKE_CURRENT_LIST_DIR}/layout.cmake)
set(EVFUSE_GNU_BINDIR "${CMAKE_INSTALL_BINDIR}")
set(EVFUSE_GNU_SYSCONFDIR "${CMAKE_INSTALL_SYSCONFDIR}")
set(EVFUSE_GNU_DATADIR "${CMAKE_INSTALL_DATADIR}")
set(EVFUSE_GNU_DOCDIR "${CMAKE_INSTALL_DOCDIR}")

# Globbed so a new service's unit template and YAML (evfuse-recorder.service.in, recorder.yaml)
# are installed without edits here; CONFIGURE_DEPENDS re-runs cmake when one appears.
file(GLOB EVFUSE_UNIT_TEMPLATES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/systemd/*.service.in)
file(GLOB EVFUSE_UNIT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/systemd/*.target)
file(GLOB EVFUSE_CONFIG_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/config/*.yaml)
file(GLOB EVFUSE_DDS_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/dds/*.xml)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/evfuse/models)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The install-time part: variables for install_runtime.cmake, then the script itself.
set(_evfuse_code "")
set(EVFUSE_PKG_UNIT_TEMPLATES ${EVFUSE_UNIT_TEMPLATES})
set(EVFUSE_PKG_UNIT_FILES ${EVFUSE_UNIT_FILES})
set(EVFUSE_PKG_CONFIG_FILES ${EVFUSE_CONFIG_FILES})
set(EVFUSE_PKG_DDS_FILES ${EVFUSE_DDS_FILES})
set(EVFUSE_PKG_SYSUSERS_FILE ${CMAKE_CURRENT_LIST_DIR}/evfuse.sysusers)
set(EVFUSE_PKG_BINARY_DIR ${PROJECT_BINARY_DIR})
foreach(var IN ITEMS EVFUSE_PKG_UNIT_TEMPLATES EVFUSE_PKG_UNIT_FILES EVFUSE_PKG_CONFIG_FILES
                     EVFUSE_PKG_DDS_FILES EVFUSE_PKG_SYSUSERS_FILE EVFUSE_PKG_BINARY_DIR
                     EVFUSE_GNU_BINDIR EVFUSE_GNU_SYSCONFDIR EVFUSE_GNU_DATADIR EVFUSE_GNU_DOCDIR
                     EVFUSE_SYSTEMD_UNIT_DIR EVFUSE_SYSTEMD_UNIT_DIR_USR EVFUSE_SYSUSERS_DIR_USR)
  string(APPEND _evfuse_code "set(${var} \"${${var}}\")\n")
endforeach()
install(CODE "${_evfuse_code}")
install(SCRIPT ${CMAKE_CURRENT_LIST_DIR}/install_runtime.cmake)
