# drivers/sim: the simulated world, its sensors and devices (issue 3).
# The image renderers (render_*.cpp, raycast*.cpp, owned by sim-render) are globbed in,
# so they are picked up without editing this file. Every drivers/sim/*_test.cpp becomes
# a GoogleTest executable sim_<name> linked with att_sim and OpenCV.
file(GLOB _sim_render_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/render_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/raycast*.cpp)
list(FILTER _sim_render_sources EXCLUDE REGEX "_test\\.cpp$")
list(SORT _sim_render_sources)

att_library(att_sim
  SOURCES
    scenario.cpp
    people.cpp
    laser.cpp
    textures.cpp
    world.cpp
    truth.cpp
    head.cpp
    devices.cpp
    lockstep.cpp
    rooms.cpp
    ${_sim_render_sources}
  DEPS att_hal att_config Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_objdetect
       nlohmann_json::nlohmann_json Threads::Threads)

# World::render_tof/render_colour call the renderers only once their definitions exist.
set(_have_tof 0)
set(_have_colour 0)
foreach(f ${_sim_render_sources})
  file(STRINGS ${f} _m REGEX "^void[ \t]+render_tof[ \t]*\\(")
  if(_m)
    set(_have_tof 1)
  endif()
  file(STRINGS ${f} _m REGEX "^void[ \t]+render_colour[ \t]*\\(")
  if(_m)
    set(_have_colour 1)
  endif()
endforeach()
target_compile_definitions(att_sim PRIVATE
  ATT_SIM_HAVE_RENDER_TOF=${_have_tof} ATT_SIM_HAVE_RENDER_COLOUR=${_have_colour}
  ATT_SIM_ASSET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets"
  ATT_SIM_INSTALLED_ASSET_DIR="${CMAKE_INSTALL_FULL_DATADIR}/attentiond/sim")

file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(SORT _sim_tests)
foreach(t ${_sim_tests})
  get_filename_component(_name ${t} NAME_WE)
  att_test(sim_${_name} SOURCES ${t} DEPS att_sim ${OpenCV_LIBS} LABELS sim)
endforeach()

install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/attentiond/sim
        OPTIONAL)
