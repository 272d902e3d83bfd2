# Installs the shipped configuration (/etc/attentiond) and the data other areas ship
# (scenarios, models, assets -> <prefix>/share/attentiond, found by the daemon through
# its data search order: daemon/paths.hpp, docs/architecture.md "Files").
set(ATT_SYSCONF_DIR "/etc/attentiond" CACHE PATH "Where the daemon's config files are installed")
install(FILES ${CMAKE_CURRENT_LIST_DIR}/attentiond.yaml ${CMAKE_CURRENT_LIST_DIR}/attentiond-fake.yaml
        DESTINATION ${ATT_SYSCONF_DIR})
foreach(d scenarios models assets objects faces textures dds)
  if(IS_DIRECTORY ${CMAKE_CURRENT_LIST_DIR}/${d})
    install(DIRECTORY ${CMAKE_CURRENT_LIST_DIR}/${d} DESTINATION ${CMAKE_INSTALL_DATADIR}/attentiond)
  endif()
endforeach()
