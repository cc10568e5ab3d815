# Python package tests (issue 12): tests/python/python.sh NAME BUILD SRC PYTHON.
foreach(t io module example install)
  add_test(NAME python.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python.sh ${t} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(python.${t} PROPERTIES TIMEOUT 600)
endforeach()
set_tests_properties(python.module PROPERTIES PROCESSORS 2)
