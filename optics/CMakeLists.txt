# seatwin::optics — layer 1, beside slam/: the laser scanner's calibrated measurement model (refraction at flat
# ports, pinhole camera, laser projector and galvanometer mirror, the per-step sheets and their triangulation, the
# scanner description). No rendering and no scene: `seatwin slam` triangulates recorded stripe pixels with it,
# on real data as on simulated. Uses sim only (plus Eigen; Ceres privately for the sheet fits).
seatwin_add_module(optics
  SOURCES
    refraction.cpp
    flat_port.cpp
    pinhole.cpp
    refractive_camera.cpp
    laser_projector.cpp
    laser_scanner_config.cpp
    cone_family.cpp
    calib_camera_viewport.cpp
    calib_laser_viewport.cpp
    calib_laser_in_air.cpp
    calib_laser_joint.cpp
    corner_phase_model.cpp
    calib_camera_in_air.cpp  # the only OpenCV user (chessboard corners, calibrateCamera)
    sheet_surfaces.cpp
    triangulation.cpp
    triangulation_covariance.cpp
    stripe_cloud.cpp
  PUBLIC_LIBS seatwin::sim Eigen3::Eigen
  PRIVATE_LIBS Ceres::ceres opencv_core opencv_imgproc opencv_calib3d opencv_imgcodecs)
