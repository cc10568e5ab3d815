# Renderer tests (issue 6): library checks on synthetic lattice snapshots and the spmhd-render command line.
add_executable(test_render test_render.cpp)
target_link_libraries(test_render PRIVATE spmhd_render)
set_target_properties(test_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
foreach(t maps png cli montage sod)
  add_test(NAME render.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render.sh ${t} ${CMAKE_BINARY_DIR})
  set_tests_properties(render.${t} PROPERTIES TIMEOUT 300)
endforeach()
set_tests_properties(render.maps render.png PROPERTIES LABELS sanitize)
