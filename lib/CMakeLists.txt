add_library(imudrop STATIC
  imd_err.c
  imd_opt.c
  imd_stream.c
  imd_layout.c
  imd_tape.c
  imd_frames.c
  imd_decode.c
  imd_listing.c
  imd_curve.c
  imd_flags.c
  imd_ini.c
  imd_spectrum.c
  imd_table.c
  imd_fftspec.c
  imd_kin.c
  imd_fit.c
  imd_motion.c
  imd_synth.c
  imd_calib.c
  imd_axes.c
  imd_model.c
  imd_sim.c
  imd_peaks.c
  imd_compare.c
  imd_flight.c
)
target_include_directories(imudrop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CSV_INCLUDE_DIR})
target_link_libraries(imudrop PUBLIC ${CSV_LIBRARY} PkgConfig::INIH PkgConfig::GSL PkgConfig::FFTW3 m)
