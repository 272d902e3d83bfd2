# Face photographs for the simulator's heads, with their licences (see LICENSE.md).
# face_px: the face box [x, y, width, height] in pixels found by OpenCV 4.6's
# haarcascade_frontalface_default.xml (frontal) / haarcascade_profileface.xml (profile),
# scaleFactor 1.1, minNeighbors 3, measured once on these files. The simulator crops a
# region around this box (drivers/sim/textures.cpp) and maps it onto the head.
# looks: for profile photos, the direction the face looks in the image (left|right).
faces:
  - {name: astronaut, file: astronaut.png, view: frontal, face_px: [177, 66, 95, 95]}
  - {name: grace_hopper, file: grace_hopper.jpg, view: frontal, face_px: [155, 105, 222, 222]}
  - {name: camera, file: camera.png, view: profile, looks: right, face_px: [146, 81, 122, 122]}
