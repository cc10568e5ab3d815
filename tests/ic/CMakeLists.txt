# Initial conditions from outside and the run-long XDMF (issue 12): tests/ic/ic.sh NAME BUILD SRC PYTHON.
# The ICs are written by examples/ics/orszag_tang_ic.py (h5py), so these need the Python stack.
spmhd_test_exe(api_particles api_particles.cpp)
if(SPMHD_HAVE_PYTHON)
  foreach(t orszag_tang bad xdmf)
    add_test(NAME ic.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ic.sh ${t} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${Python3_EXECUTABLE})
    set_tests_properties(ic.${t} PROPERTIES PROCESSORS 2 TIMEOUT 600)
  endforeach()
endif()
