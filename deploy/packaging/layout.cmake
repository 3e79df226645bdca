# @brief evfuse_install_layout(PREFIX): the absolute install folders of evfuse for an install prefix,
# with GNUInstallDirs' rules (sysconfdir /etc for the prefixes / and /usr, /etc/opt/X for /opt/X,
# else PREFIX/etc). Used at configure time (the package's conffiles) and again at install time by
# install_runtime.cmake, so `cmake --install build --prefix P` lays out for P, not for the
# configure-time prefix. Needs EVFUSE_GNU_{BINDIR,SYSCONFDIR,DATADIR,DOCDIR} (CMAKE_INSTALL_*,
# relative or absolute), EVFUSE_SYSTEMD_UNIT_DIR_USR and EVFUSE_SYSUSERS_DIR_USR (the distribution's
# folders for the prefix /usr) and optionally EVFUSE_SYSTEMD_UNIT_DIR (absolute override). Sets
# EVFUSE_L_{BINDIR,CONFDIR,MODELSDIR,DOCDIR,UNITDIR,SYSUSERSDIR,STATEDIR} in the caller's scope.

function(evfuse_install_layout prefix)
  string(REGEX REPLACE "(.)/+$" "\\1" prefix "${prefix}")
  # <prefix>/<dir> unless dir is absolute.
  macro(_evfuse_full out dir)
    if(IS_ABSOLUTE "${dir}")
      set(${out} "${dir}")
    elseif(prefix STREQUAL "/")
      set(${out} "/${dir}")
    else()
      set(${out} "${prefix}/${dir}")
    endif()
  endmacro()

  _evfuse_full(bindir "${EVFUSE_GNU_BINDIR}")
  _evfuse_full(datadir "${EVFUSE_GNU_DATADIR}")
  _evfuse_full(docdir "${EVFUSE_GNU_DOCDIR}")
  if(IS_ABSOLUTE "${EVFUSE_GNU_SYSCONFDIR}")
    set(sysconfdir "${EVFUSE_GNU_SYSCONFDIR}")
  elseif(prefix STREQUAL "/" OR prefix STREQUAL "/usr")
    set(sysconfdir "/${EVFUSE_GNU_SYSCONFDIR}")
  elseif(prefix MATCHES "^/opt/(.*)")
    set(sysconfdir "/${EVFUSE_GNU_SYSCONFDIR}/opt/${CMAKE_MATCH_1}")
  else()
    set(sysconfdir "${prefix}/${EVFUSE_GNU_SYSCONFDIR}")
  endif()

  # systemd reads units from /lib/systemd/system, /usr/lib/systemd/system and
  # /usr/local/lib/systemd/system (`systemd-analyze unit-paths`); other prefixes need a link.
  if(EVFUSE_SYSTEMD_UNIT_DIR)
    set(unitdir "${EVFUSE_SYSTEMD_UNIT_DIR}")
  elseif(prefix STREQUAL "/" OR prefix STREQUAL "/usr")
    set(unitdir "${EVFUSE_SYSTEMD_UNIT_DIR_USR}")
  else()
    set(unitdir "${prefix}/lib/systemd/system")
  endif()
  if(prefix STREQUAL "/" OR prefix STREQUAL "/usr")
    set(sysusersdir "${EVFUSE_SYSUSERS_DIR_USR}")
  else()
    set(sysusersdir "${prefix}/lib/sysusers.d")
  endif()

  set(EVFUSE_L_BINDIR "${bindir}" PARENT_SCOPE)
  set(EVFUSE_L_CONFDIR "${sysconfdir}/evfuse" PARENT_SCOPE)
  set(EVFUSE_L_MODELSDIR "${datadir}/evfuse/models" PARENT_SCOPE)
  set(EVFUSE_L_DOCDIR "${docdir}" PARENT_SCOPE)
  set(EVFUSE_L_UNITDIR "${unitdir}" PARENT_SCOPE)
  set(EVFUSE_L_SYSUSERSDIR "${sysusersdir}" PARENT_SCOPE)
  # StateDirectory=evfuse of the units: always /var/lib/evfuse, whatever the prefix.
  set(EVFUSE_L_STATEDIR "/var/lib/evfuse" PARENT_SCOPE)
endfunction()
