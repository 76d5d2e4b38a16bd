# Sources of the scanner-arm calibration (Palomer Ch.6 §4.2, Eq 3-4), relative to manip/; included by
# manip/CMakeLists.txt into the seatwin_manip module.
set(SEATWIN_MANIP_CALIB_SOURCES
)
