# The Debian package (issue 18): `cpack -G DEB` in a build folder (tools/build-deb.sh)
# builds attentiond_<version>_<arch>.deb with every installed file: the binaries, the
# configs in /etc/attentiond (dpkg conffiles), the systemd units, the sysusers.d entry
# and the data in /usr/share/attentiond. The maintainer scripts (cmake/debian/) create
# the attentiond user with systemd-sysusers and enable nothing: the admin runs
# `systemctl enable --now attentiond`. They honour DPKG_ROOT, so the package test can
# install it into a throwaway root (tests/package/deb_test.sh).
set(ATT_DEB_DIR ${CMAKE_CURRENT_LIST_DIR}/debian)
# who builds the package for a robot fleet sets their own (cmake -DATT_DEB_MAINTAINER=...)
set(ATT_DEB_MAINTAINER "attentiond maintainers <attentiond@example.org>" CACHE STRING "Maintainer of the .deb")

# /usr/share/doc/attentiond: copyright, changelog.Debian.gz (Debian policy 12.5, 12.7)
install(FILES ${ATT_DEB_DIR}/copyright ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/attentiond)
set(_changelog ${PROJECT_BINARY_DIR}/changelog.Debian)
string(TIMESTAMP _deb_date "%a, %d %b %Y %H:%M:%S +0000" UTC)
file(WRITE ${_changelog}
     "attentiond (${PROJECT_VERSION}) unstable; urgency=medium\n\n"
     "  * Built from the attentiond source tree (see its git log for changes).\n\n"
     " -- ${ATT_DEB_MAINTAINER}  ${_deb_date}\n")
add_custom_command(OUTPUT ${_changelog}.gz COMMAND gzip -9nkf ${_changelog} DEPENDS ${_changelog}
                   COMMENT "changelog.Debian.gz")
add_custom_target(att_deb_changelog ALL DEPENDS ${_changelog}.gz)
install(FILES ${_changelog}.gz DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/attentiond)

# conffiles: every installed file under /etc/attentiond
set(_conffiles ${PROJECT_BINARY_DIR}/debian/conffiles)
file(WRITE ${_conffiles} "${ATT_SYSCONF_DIR}/attentiond.yaml\n${ATT_SYSCONF_DIR}/attentiond-fake.yaml\n")
foreach(s postinst postrm)
  configure_file(${ATT_DEB_DIR}/${s} ${PROJECT_BINARY_DIR}/debian/${s} COPYONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME attentiond)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${ATT_DEB_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "joint-attention perception daemon for domestic service robots")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "attentiond tracks the people around a robot with two laser scanners,\n"
    " verifies them with a colour camera, recognises pointing gestures from a\n"
    " Time-of-Flight camera and shown objects, and points the robot's head at\n"
    " the person that matters, over CANopen. It runs as a systemd service and\n"
    " answers a JSON command socket; simulated hardware is built in.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://localhost/attentiond")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${_conffiles} ${PROJECT_BINARY_DIR}/debian/postinst
    ${PROJECT_BINARY_DIR}/debian/postrm)
include(CPack)
