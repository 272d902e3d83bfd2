# make-object-textures: draws the procedural object textures in config/objects/ (issue 6).
add_executable(make-object-textures main.cpp)
target_link_libraries(make-object-textures PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
att_warnings(make-object-textures)
