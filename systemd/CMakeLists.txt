# systemd units (installed to /lib/systemd/system, the Debian location) and the
# sysusers.d entry for the attentiond user.
set(ATT_SYSTEMD_UNIT_DIR "/lib/systemd/system" CACHE PATH "Where the systemd units are installed")
set(ATT_SYSUSERS_DIR "/usr/lib/sysusers.d" CACHE PATH "Where the sysusers.d entry is installed")
install(FILES attentiond.service attentiond.socket DESTINATION ${ATT_SYSTEMD_UNIT_DIR})
install(FILES attentiond.sysusers DESTINATION ${ATT_SYSUSERS_DIR} RENAME attentiond.conf)
