# Unit tests: one program per lib module, known answers, tests/imd_test.h.
foreach(t frames tape stream layout listing opt curve calib spectrum)
  add_executable(test_${t} test_${t}.c)
  target_link_libraries(test_${t} PRIVATE imudrop)
  target_compile_definitions(test_${t} PRIVATE IMD_CALIB_DIR="${IMD_CALIB_DIR}"
    IMD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME unit_${t} COMMAND test_${t})
endforeach()

# Golden CLI cases (tests/cli/run.sh): exit statuses, malformed input, outputs.
function(imd_cli name status)
  add_test(NAME cli_${name} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/run.sh ${name} ${status} ${ARGN})
  set_tests_properties(cli_${name} PROPERTIES ENVIRONMENT
    "IMD_SOURCE_DIR=${PROJECT_SOURCE_DIR};IMD_TOOLS_DIR=$<TARGET_FILE_DIR:decode>")
endfunction()

set(TINY -l tests/data/tiny-layout.ini)
set(TINYS "-l tests/data/tiny-layout.ini") # inside sh -c strings

# decode: outputs
imd_cli(decode_tiny 0 --stdout decode_tiny.csv --stderr "dumps: 2, frames: 4" -- decode ${TINY} tests/data/tiny.lst)
imd_cli(decode_tiny_stdin 0 --stdout decode_tiny_stdin.csv --stdin tests/data/tiny.lst -- decode ${TINY})
imd_cli(decode_tiny_dash 0 --stdout-has "tiny-layout.ini - | frames=4" --stdin tests/data/tiny.lst -- decode ${TINY} -)
imd_cli(decode_healed 0 --stdout decode_healed.csv --stderr "tests/data/tiny-healed.lst:4: damaged line: byte 5: 'G' is not a hex digit" -- decode ${TINY} tests/data/tiny-healed.lst)
imd_cli(decode_lost 1 --stdout decode_lost.csv --stderr "missing bytes: 16 (0x0020-0x002F)" -- decode ${TINY} tests/data/tiny-lost.lst)
imd_cli(decode_conflict 1 --stdout decode_conflict.csv --stderr "conflicting bytes (suspect): 1 (0x0031)" -- decode ${TINY} tests/data/tiny-conflict.lst)
imd_cli(decode_fault 0 --stdout decode_fault.csv --stderr "fault corrections: r=1 ax=0 az=1" -- decode ${TINY} tests/data/tiny-fault.lst)
imd_cli(decode_no_fault_filter 0 --stdout decode_no_fault_filter.csv --stderr "fault filter off" -- decode ${TINY} --no-fault-filter tests/data/tiny-fault.lst)
imd_cli(decode_fault_threshold 0 --stdout-has "fault_corrections r=0 ax=0 az=0" -- decode ${TINY} --fault-threshold 300 tests/data/tiny-fault.lst)
imd_cli(decode_quiet 0 --quiet --stdout-has "0.3,2096,2097,2098,2099,2100,2101,2102,2103," -- decode ${TINY} -q tests/data/tiny.lst)
imd_cli(decode_rate 0 --stdout decode_rate.csv -- decode ${TINY} --rate 20 tests/data/tiny.lst)
imd_cli(decode_reserved 0 --stdout decode_reserved.csv --stderr "trailing bytes: 6" -- decode ${TINY} --reserved 0x0010-0x0015 tests/data/tiny.lst)
imd_cli(decode_demo 0 --stdout decode_demo.csv --stderr "fault corrections: r=2 ax=1 az=1" -- decode drops/demo/demo.lst)
# decode: bad input and usage
imd_cli(decode_not_listing 3 --one-line --stderr "decode: tests/data/not-a-listing.txt: no data line" -- decode ${TINY} tests/data/not-a-listing.txt)
imd_cli(decode_binary 3 --one-line --stderr "binary.png: no data line" -- decode ${TINY} tests/data/binary.png)
imd_cli(decode_empty 3 --one-line --stderr "(standard input): no data line" -- decode ${TINY})
imd_cli(decode_missing_file 4 --one-line --stderr "decode: tests/data/nonexistent.lst: cannot open: No such file" -- decode ${TINY} tests/data/nonexistent.lst)
imd_cli(decode_bad_layout 3 --one-line --stderr "decode: tests/data/bad-layout.ini:6: scan.rate_hz: 'ten' is not a positive rate" -- decode -l tests/data/bad-layout.ini tests/data/tiny.lst)
imd_cli(decode_missing_layout 4 --one-line --stderr "cannot open layout" -- decode -l tests/data/nonexistent.ini tests/data/tiny.lst)
imd_cli(decode_unknown_option 2 --one-line --stderr "decode: unknown option '--frobnicate'" -- decode --frobnicate)
imd_cli(decode_bad_rate 2 --one-line --stderr "option '--rate': 'abc' is not a number" -- decode ${TINY} --rate=abc tests/data/tiny.lst)
imd_cli(decode_bad_reserved 2 --one-line --stderr "option '--reserved'" -- decode ${TINY} --reserved 0x0000-0x0005 tests/data/tiny.lst)
imd_cli(decode_value_missing 2 --one-line --stderr "option '--layout' needs a value" -- decode --layout)
imd_cli(decode_flag_with_value 2 --one-line --stderr "takes no value" -- decode --quiet=yes)
imd_cli(decode_two_operands 2 --one-line --stderr "one listing at most" -- decode ${TINY} tests/data/tiny.lst tests/data/tiny.lst)
imd_cli(decode_help 0 --stdout-has "Usage: decode [OPTION]... [LISTING]" --quiet -- decode --help)
imd_cli(decode_help_short 0 --stdout-has "--no-fault-filter" -- decode -h)
imd_cli(decode_version 0 --stdout-has "decode (imudrop) 0.1.0" -- decode --version)
imd_cli(decode_man 0 --stdout-has ".SH EXIT STATUS" -- decode --man)

# encode, and the loop decode | encode | decode
imd_cli(encode_tiny 0 --stdout encode_tiny.lst -- encode ${TINY} --title "DROP 99  TINY TEST" --leader 12 tests/golden/decode_tiny.csv)
imd_cli(encode_variants 0 --stdout encode_variants.lst -- encode ${TINY} --copies 1 --eol lf --parity mark --no-prompt --leader 0 --addr-digits 8 --colon --lower tests/golden/decode_tiny.csv)
imd_cli(encode_damage 0 --stdout encode_damage.lst -- encode ${TINY} --eol lf --leader 0 --damage 1:0x10:nonhex,1:0x20:short,2:0x20:long,2:0x30:toomany tests/golden/decode_tiny.csv)
imd_cli(loop_tiny 0 --stdout decode_tiny_rows.csv -- sh -c "decode ${TINYS} -q tests/data/tiny.lst | encode ${TINYS} --parity even --eol cr | decode ${TINYS} -q | grep -v '^#'")
imd_cli(loop_demo 0 --stdout-has "frames=408 dumps=2 damaged_lines=0" -- sh -c "decode -q drops/demo/demo.lst | encode | decode -q")
imd_cli(encode_missing_column 3 --one-line --stderr "no column 'spare_code'" -- sh -c "cut -d, -f1-8 tests/golden/decode_tiny.csv | encode ${TINYS}")
imd_cli(encode_missing_cell 3 --one-line --stderr "decode_lost.csv:25: column 'r_code': '' is not a code 0-4095" -- encode ${TINY} tests/golden/decode_lost.csv)
imd_cli(encode_bad_cell 3 --one-line --stderr "(standard input):2: column 'p_code': 'abc' is not a number" -- sh -c "printf 't_s,p_code,q_code,r_code,ax_code,ay_code,az_code,dp_code,spare_code\\n0,abc,1,2,3,4,5,6,7\\n' | encode ${TINYS}")
imd_cli(encode_short_row 3 --one-line --stderr "(standard input):2: row has 3 cells, the header has 9" -- sh -c "printf 't_s,p_code,q_code,r_code,ax_code,ay_code,az_code,dp_code,spare_code\\n0,1,2\\n' | encode ${TINYS}")
imd_cli(encode_empty 3 --one-line --stderr "no header row" -- encode ${TINY})
imd_cli(encode_too_many_frames 3 --one-line --stderr "408 frames do not fit" -- sh -c "decode -q drops/demo/demo.lst | encode ${TINYS}")
imd_cli(encode_bad_eol 2 --one-line --stderr "option '--eol': 'xyz' is not one of" -- encode --eol xyz)
imd_cli(encode_bad_damage 2 --one-line --stderr "option '--damage'" -- encode --damage 1:0x10:weird)
imd_cli(encode_help 0 --stdout-has "Usage: encode" -- encode --help)

# Documentation examples run as tests: every page with ```console blocks.
foreach(page decode encode formats calib)
  add_test(NAME doc_${page} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/doc_examples.sh docs/${page}.md)
  set_tests_properties(doc_${page} PROPERTIES ENVIRONMENT
    "IMD_SOURCE_DIR=${PROJECT_SOURCE_DIR};IMD_TOOLS_DIR=$<TARGET_FILE_DIR:decode>")
endforeach()

# calib
set(TINYSET --set tests/data/tinyset/tiny-set.ini)
set(TINYSETS "--set tests/data/tinyset/tiny-set.ini") # inside sh -c strings
imd_cli(calib_tiny 1 --stdout calib_tiny.csv --stderr "p      converted 6, missing 0, saturated 1, out of range 1" -- calib ${TINYSET} tests/data/codes-edge.csv)
imd_cli(calib_dp_zero 1 --stdout-has "#@ calib.dp_zero_V 0.5 (given)" -- calib -q ${TINYSET} --dp-zero 0.5 tests/data/codes-edge.csv)
imd_cli(calib_dp_zero_from 1 --stdout-has "calib.dp_zero_V 1.7 (mean of 8 readings of tests/data/codes-edge.csv)" -- calib -q ${TINYSET} --dp-zero-from tests/data/codes-edge.csv tests/data/codes-edge.csv)
imd_cli(calib_demo 0 --stdout calib_demo.csv -- sh -c "decode -q drops/demo/demo.lst | calib -q")
imd_cli(calib_lost 1 --stdout-has ",,,,,,,,r:M ax:M ay:M az:M dp:M spare:M" -- sh -c "decode -q -l tests/data/tiny-layout.ini tests/data/tiny-lost.lst | calib -q")
imd_cli(calib_not_decoded 3 --one-line --stderr "no '#@ channels' and '#@ mux' metadata" -- sh -c "grep -v '^#@' tests/data/codes-edge.csv | calib ${TINYSETS}")
imd_cli(calib_no_column 3 --one-line --stderr "no column 'spare_code'" -- sh -c "cut -d, -f1-5,7 tests/data/codes-edge.csv | calib ${TINYSETS}")
imd_cli(calib_bad_code 3 --one-line --stderr "(standard input):7: column 'ax_code': '2548.5' is not a code 0-4095" -- sh -c "sed 's/^0.1,1,1548,2548,/0.1,1,1548,2548.5,/' tests/data/codes-edge.csv | calib ${TINYSETS}")
imd_cli(calib_bad_flags 3 --one-line --stderr "flags: 'oops' is not CHANNEL:LETTERS" -- sh -c "sed 's/,p:F$/,oops/' tests/data/codes-edge.csv | calib ${TINYSETS}")
imd_cli(calib_no_sensor 3 --one-line --stderr "no [channel q]" -- sh -c "decode -q drops/demo/demo.lst | calib ${TINYSETS}")
imd_cli(calib_bad_set 3 --one-line --stderr "bad-layout.ini:2: [memory] ram: unknown section or key" -- calib --set tests/data/bad-layout.ini tests/data/codes-edge.csv)
imd_cli(calib_missing_set 4 --one-line --stderr "cannot open calibration set" -- calib --set tests/data/nonexistent.ini tests/data/codes-edge.csv)
imd_cli(calib_both_zeros 2 --one-line --stderr "not both" -- calib --dp-zero 0 --dp-zero-from x tests/data/codes-edge.csv)
imd_cli(calib_empty 3 --one-line --stderr "no header row" -- calib ${TINYSET})
imd_cli(calib_unknown_option 2 --one-line --stderr "unknown option '--frobnicate'" -- calib --frobnicate)
imd_cli(calib_help 0 --stdout-has "Usage: calib [OPTION]... [STREAM]" -- calib --help)
