# Python package spmhd: the readers (spmhd/io.py), the Module class (spmhd/module.py) and the
# pybind11 binding spmhd._spmhd of the coupling API, linked to libspmhd.so. Built into
# BUILD/python/spmhd (tests import it from there) and installed into SPMHD_PYTHON_INSTALL_DIR.
set(SPMHD_PY_BUILD ${CMAKE_BINARY_DIR}/python/spmhd)
Python3_add_library(spmhd_python MODULE WITH_SOABI src/spmhd_python.cpp)
set_target_properties(spmhd_python PROPERTIES OUTPUT_NAME _spmhd LIBRARY_OUTPUT_DIRECTORY ${SPMHD_PY_BUILD})
target_include_directories(spmhd_python PRIVATE ${SPMHD_PYBIND11_INCLUDE} ${SPMHD_PETSC4PY_INCLUDE})
target_link_libraries(spmhd_python PRIVATE spmhd_shared)
target_compile_options(spmhd_python PRIVATE -Wall -Wno-unused-parameter -fvisibility=hidden)
target_compile_definitions(spmhd_python PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
file(GLOB SPMHD_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spmhd/*.py)
foreach(f ${SPMHD_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${SPMHD_PY_BUILD}/${n} COPYONLY)
endforeach()

set(SPMHD_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE STRING "Where cmake --install puts the Python package spmhd (relative to the prefix)")
# The extension finds the installed libspmhd.so relative to itself.
file(RELATIVE_PATH SPMHD_PY_TO_LIB /${SPMHD_PYTHON_INSTALL_DIR}/spmhd /${CMAKE_INSTALL_LIBDIR})
set_target_properties(spmhd_python PROPERTIES INSTALL_RPATH "$ORIGIN/${SPMHD_PY_TO_LIB}")
install(TARGETS spmhd_python LIBRARY DESTINATION ${SPMHD_PYTHON_INSTALL_DIR}/spmhd)
install(FILES ${SPMHD_PY_SOURCES} DESTINATION ${SPMHD_PYTHON_INSTALL_DIR}/spmhd)
