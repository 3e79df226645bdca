# @brief Install-time part of the install (included by cmake_install.cmake, so it runs in
# `cmake --install` and in cpack): lays out for the install-time CMAKE_INSTALL_PREFIX, not for the
# configure-time one. Generates the systemd units from deploy/systemd/*.service.in with the
# installed paths, the installed copies of deploy/config/*.yaml (shipped models and recordings
# rewritten to their installed folders), and installs them with the DDS profiles, the static units
# and the sysusers.d file. file(INSTALL) prepends $ENV{DESTDIR} to the absolute destinations.
# Runs at the scope of cmake_install.cmake (not in a function): file(INSTALL) records the files in
# the install manifest of that scope. Inputs (set by install.cmake): EVFUSE_PKG_* and EVFUSE_GNU_*.

include("${CMAKE_CURRENT_LIST_DIR}/layout.cmake")
evfuse_install_layout("${CMAKE_INSTALL_PREFIX}")
message(STATUS "evfuse layout for prefix ${CMAKE_INSTALL_PREFIX}: binaries ${EVFUSE_L_BINDIR}, "
               "configs ${EVFUSE_L_CONFDIR}, models ${EVFUSE_L_MODELSDIR}, units ${EVFUSE_L_UNITDIR}, "
               "sysusers ${EVFUSE_L_SYSUSERSDIR}, state ${EVFUSE_L_STATEDIR}")
if(NOT EVFUSE_L_UNITDIR MATCHES "^(/usr/local|/usr|)/lib/systemd/system$")
  message(STATUS "evfuse: systemd does not read units from ${EVFUSE_L_UNITDIR}: link them into "
                 "/etc/systemd/system (systemctl link) or set EVFUSE_SYSTEMD_UNIT_DIR")
endif()

# One generation folder per (DESTDIR, prefix): concurrent installs of one build tree (a test and
# cpack) do not overwrite each other's files.
string(MD5 _evfuse_key "$ENV{DESTDIR}|${CMAKE_INSTALL_PREFIX}")
set(_evfuse_gen "${EVFUSE_PKG_BINARY_DIR}/packaging/install-${_evfuse_key}")
file(REMOVE_RECURSE "${_evfuse_gen}")
file(MAKE_DIRECTORY "${_evfuse_gen}/systemd" "${_evfuse_gen}/config")

# Units: the placeholders of the templates (the configure-time names, kept for the templates).
set(CMAKE_INSTALL_FULL_BINDIR "${EVFUSE_L_BINDIR}")
set(EVFUSE_CONFIG_DIR "${EVFUSE_L_CONFDIR}")
set(EVFUSE_DOC_DIR "${EVFUSE_L_DOCDIR}")
set(EVFUSE_MODELS_DIR "${EVFUSE_L_MODELSDIR}")
set(EVFUSE_STATE_DIR "${EVFUSE_L_STATEDIR}")
set(_evfuse_units "")
foreach(_tmpl IN LISTS EVFUSE_PKG_UNIT_TEMPLATES)
  get_filename_component(_unit "${_tmpl}" NAME_WLE)
  configure_file("${_tmpl}" "${_evfuse_gen}/systemd/${_unit}" @ONLY)
  file(READ "${_evfuse_gen}/systemd/${_unit}" _text)
  if(_text MATCHES "@[A-Za-z_0-9]+@")
    message(FATAL_ERROR "${_tmpl}: unknown placeholder ${CMAKE_MATCH_0}")
  endif()
  list(APPEND _evfuse_units "${_evfuse_gen}/systemd/${_unit}")
endforeach()

# Configs: the repository's copies resolve ../models and ../../../shared/data against the source
# tree; installed, the models live in <datadir>/evfuse/models and recordings in the state folder.
# ../dds/ stays relative (the profiles install beside config/).
set(_evfuse_configs "")
foreach(_yaml IN LISTS EVFUSE_PKG_CONFIG_FILES)
  get_filename_component(_name "${_yaml}" NAME)
  file(READ "${_yaml}" _text)
  string(REGEX REPLACE "(:[ \t]+[\"']?)\\.\\./models/" "\\1${EVFUSE_L_MODELSDIR}/" _text "${_text}")
  string(REGEX REPLACE "(:[ \t]+[\"']?)\\.\\./\\.\\./[^ \t\r\n#\"']*/([^/ \t\r\n#\"']+)"
                       "\\1${EVFUSE_L_STATEDIR}/recordings/\\2" _text "${_text}")
  string(CONCAT _header
         "# Installed copy of deploy/config/${_name}. Relative paths resolve against this folder\n"
         "# (../dds = ${EVFUSE_L_CONFDIR}/dds); models: ${EVFUSE_L_MODELSDIR}; recordings:\n"
         "# ${EVFUSE_L_STATEDIR}/recordings. The services cannot write here: give outputs\n"
         "# (report_path, ...) as absolute paths under ${EVFUSE_L_STATEDIR} (StateDirectory=evfuse).\n")
  file(WRITE "${_evfuse_gen}/config/${_name}" "${_header}${_text}")
  list(APPEND _evfuse_configs "${_evfuse_gen}/config/${_name}")
endforeach()

set(_evfuse_ro OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
file(INSTALL DESTINATION "${EVFUSE_L_CONFDIR}/config" TYPE FILE PERMISSIONS ${_evfuse_ro}
     FILES ${_evfuse_configs})
file(INSTALL DESTINATION "${EVFUSE_L_CONFDIR}/dds" TYPE FILE PERMISSIONS ${_evfuse_ro}
     FILES ${EVFUSE_PKG_DDS_FILES})
file(INSTALL DESTINATION "${EVFUSE_L_UNITDIR}" TYPE FILE PERMISSIONS ${_evfuse_ro}
     FILES ${_evfuse_units} ${EVFUSE_PKG_UNIT_FILES})
file(INSTALL DESTINATION "${EVFUSE_L_SYSUSERSDIR}" TYPE FILE PERMISSIONS ${_evfuse_ro}
     RENAME evfuse.conf FILES "${EVFUSE_PKG_SYSUSERS_FILE}")
