# The power-of-ten table of imd_num, computed exactly at build time.
add_executable(imd_num_gen imd_num_gen.c)
target_include_directories(imd_num_gen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/imd_num_pow10.c
  COMMAND imd_num_gen > ${CMAKE_CURRENT_BINARY_DIR}/imd_num_pow10.c
  DEPENDS imd_num_gen
  COMMENT "Writing the power-of-ten table of imd_num")

add_library(imudrop STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/imd_num_pow10.c
  imd_num.c
  imd_err.c
  imd_buf.c
  imd_opt.c
  imd_stream.c
  imd_layout.c
  imd_tape.c
  imd_frames.c
  imd_decode.c
  imd_listing.c
  imd_steffen.c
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
target_link_libraries(imudrop PUBLIC ${IMD_DEP_LIBS} m)
