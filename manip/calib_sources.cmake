# Sources of the scanner-arm calibration (Palomer Ch.6 §4.2, Eq 3-4), relative to manip/; included by
# manip/CMakeLists.txt into the seatwin_manip module.
set(SEATWIN_MANIP_CALIB_SOURCES
  arm_calib.cpp        # Eq 3-4: the two chains, the NLLS (Ceres, privately) and its covariance
  arm_calib_views.cpp  # the marker's configurations, exact and rendered/detected corners
  arm_calib_residual.cpp  # Fig 10: the scanned arm against its model
)
