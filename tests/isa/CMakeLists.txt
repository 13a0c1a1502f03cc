# The programs' two ISA paths (cmake/isa_paths.cmake), CTest label "isa":
#   isa.PathsAgree   every output of iiwa-isa-check within 1e-12 between --isa avx512 and --isa avx2
#   isa.Dispatch     --version, --isa (forced, refused), both paths in each binary, the report's isa
add_test(NAME isa.PathsAgree
  COMMAND ${IIWA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_paths.py $<TARGET_FILE:iiwa-isa-check>
          ${CMAKE_CURRENT_BINARY_DIR}/paths_agree)
set_tests_properties(isa.PathsAgree PROPERTIES LABELS isa TIMEOUT 600 SKIP_RETURN_CODE 77)
add_test(NAME isa.Dispatch
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_dispatch.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/dispatch
          ${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml)
set_tests_properties(isa.Dispatch PROPERTIES LABELS isa TIMEOUT 300)
