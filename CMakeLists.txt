cmake_minimum_required(VERSION 3.18)
project(spmhd VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# -DSPMHD_NATIVE=ON (default): -march=native, the build machine's instruction set (AVX2 or AVX-512
# and FMA on current x86): 12% less wall time on the 3D Orszag-Tang slab, the pair loops 15% faster
# (bench/README.md). Results differ from a portable build at round-off (fused multiply-adds). Such a
# binary runs only on CPUs with the build machine's instructions: -DSPMHD_NATIVE=OFF builds a
# portable one (for example where login and compute nodes differ).
option(SPMHD_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
if(SPMHD_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SPMHD_HAVE_MARCH_NATIVE)
  if(SPMHD_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
# -DSPMHD_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on every target of the build
# (scripts/test.sh --sanitize builds build-sanitize with it); the installed CMake package and
# spmhd.pc carry the flags, so a program linked against that installation links the runtimes too.
option(SPMHD_SANITIZE "Build with -fsanitize=address,undefined" OFF)
set(SPMHD_SANITIZE_FLAGS "")
if(SPMHD_SANITIZE)
  set(SPMHD_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_compile_options(${SPMHD_SANITIZE_FLAGS})
  add_link_options(${SPMHD_SANITIZE_FLAGS})
endif()
string(REPLACE ";" " " SPMHD_SANITIZE_PC "${SPMHD_SANITIZE_FLAGS}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Dependencies: Debian packages only (see scripts/install-deps.sh and ../shared/PETSC318.md).
find_package(PkgConfig REQUIRED)
find_package(MPI REQUIRED COMPONENTS C CXX)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_package(SUNDIALS REQUIRED COMPONENTS arkode nvecpetsc)

file(GLOB_RECURSE SPMHD_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER SPMHD_LIB_SOURCES EXCLUDE REGEX "/src/(app|render)/")

# libspmhd, static (libspmhd.a: the driver, renderer and tests) and shared (libspmhd.so: Python and
# the default of the installed package), from one set of position-independent objects.
add_library(spmhd_objects OBJECT ${SPMHD_LIB_SOURCES})
set_target_properties(spmhd_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
# -fno-semantic-interposition: calls inside the library stay direct (and inlinable) despite -fPIC.
target_compile_options(spmhd_objects PRIVATE -Wall -Wextra -Wno-unused-parameter -fno-semantic-interposition)
# The pair loops vectorise: -fno-math-errno lets sqrt become a vector instruction (nothing reads
# errno), -fopenmp-simd honours their `#pragma omp simd` reductions (no OpenMP runtime).
target_compile_options(spmhd_objects PRIVATE -fno-math-errno -fopenmp-simd)
# No MPI C++ bindings (a consumer linking through spmhd.pc must not need libmpi_cxx).
target_compile_definitions(spmhd_objects PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
add_library(spmhd STATIC $<TARGET_OBJECTS:spmhd_objects>)
add_library(spmhd_shared SHARED $<TARGET_OBJECTS:spmhd_objects>)
set_target_properties(spmhd PROPERTIES EXPORT_NAME spmhd_static)
set_target_properties(spmhd_shared PROPERTIES OUTPUT_NAME spmhd EXPORT_NAME spmhd_shared VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
foreach(t spmhd_objects spmhd spmhd_shared)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PUBLIC PkgConfig::PETSC PkgConfig::HDF5 MPI::MPI_CXX MPI::MPI_C
                        SUNDIALS::arkode SUNDIALS::nvecpetsc)
endforeach()
if(SPMHD_SANITIZE)  # consumers of the (installed) libraries link the sanitizer runtime too
  foreach(t spmhd spmhd_shared)
    target_compile_options(${t} INTERFACE ${SPMHD_SANITIZE_FLAGS})
    target_link_options(${t} INTERFACE ${SPMHD_SANITIZE_FLAGS})
  endforeach()
endif()

add_executable(spmhd_driver src/app/main.cpp)
set_target_properties(spmhd_driver PROPERTIES OUTPUT_NAME spmhd)
target_link_libraries(spmhd_driver PRIVATE spmhd)

# Renderer (issue 6): its own library on libpng and the spmhd-render program beside spmhd.
find_package(PNG REQUIRED)
file(GLOB SPMHD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/render/*.cpp)
add_library(spmhd_render STATIC ${SPMHD_RENDER_SOURCES})
target_link_libraries(spmhd_render PUBLIC spmhd PNG::PNG)
target_compile_options(spmhd_render PRIVATE -Wall -Wextra -Wno-unused-parameter)
add_executable(spmhd_render_exe src/app/render_main.cpp)
set_target_properties(spmhd_render_exe PROPERTIES OUTPUT_NAME spmhd-render)
target_link_libraries(spmhd_render_exe PRIVATE spmhd_render)

# Install: headers, both libraries, driver, CMake package (find_package(spmhd) -> spmhd::spmhd, the
# shared library, or the static one with spmhd_USE_STATIC_LIBS; spmhd::spmhd_shared and
# spmhd::spmhd_static by name) and spmhd.pc (shared) / spmhd-static.pc.
set(SPMHD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/spmhd)
install(TARGETS spmhd spmhd_shared EXPORT spmhdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS spmhd_driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/spmhd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT spmhdTargets NAMESPACE spmhd:: DESTINATION ${SPMHD_CMAKE_DIR})
configure_package_config_file(cmake/spmhdConfig.cmake.in ${CMAKE_BINARY_DIR}/spmhdConfig.cmake
                              INSTALL_DESTINATION ${SPMHD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/spmhdConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/spmhdConfig.cmake ${CMAKE_BINARY_DIR}/spmhdConfigVersion.cmake DESTINATION ${SPMHD_CMAKE_DIR})
# The .pc files find the prefix from their own location, so they are right for any --prefix.
file(RELATIVE_PATH SPMHD_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" SPMHD_PC_TO_PREFIX ${SPMHD_PC_TO_PREFIX})
foreach(kind shared static)
  if(kind STREQUAL "shared")
    set(SPMHD_PC_NAME spmhd)
    set(SPMHD_PC_DESC "")
    set(SPMHD_PC_LIB "-L\${libdir} -Wl,-rpath,\${libdir} -lspmhd")
  else()
    set(SPMHD_PC_NAME spmhd-static)
    set(SPMHD_PC_DESC " (static library)")
    set(SPMHD_PC_LIB "\${libdir}/libspmhd.a")
  endif()
  configure_file(cmake/spmhd.pc.in ${CMAKE_BINARY_DIR}/${SPMHD_PC_NAME}.pc.in @ONLY)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/${SPMHD_PC_NAME}.pc INPUT ${CMAKE_BINARY_DIR}/${SPMHD_PC_NAME}.pc.in)
  install(FILES ${CMAKE_BINARY_DIR}/${SPMHD_PC_NAME}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# Python package spmhd (python/): needs a python3 with numpy, h5py, pybind11 and petsc4py (Debian's
# python3-* packages, scripts/install-deps.sh). The first interpreter that imports them: the given
# Python3_EXECUTABLE, else python3 on PATH, else /usr/bin/python3.
option(SPMHD_PYTHON "Build the Python package spmhd" ON)
set(SPMHD_HAVE_PYTHON OFF)
if(SPMHD_PYTHON)
  set(_spmhd_py_check "import numpy, h5py, pybind11, petsc4py; print(pybind11.get_include()); print(petsc4py.get_include())")
  set(_spmhd_py_candidates ${Python3_EXECUTABLE})
  if(NOT Python3_EXECUTABLE)
    find_program(_spmhd_path_python3 python3)
    set(_spmhd_py_candidates ${_spmhd_path_python3} /usr/bin/python3)
  endif()
  foreach(py IN LISTS _spmhd_py_candidates)
    execute_process(COMMAND ${py} -c "${_spmhd_py_check}" OUTPUT_VARIABLE _spmhd_py_out RESULT_VARIABLE _spmhd_py_rc
                    ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_spmhd_py_rc EQUAL 0)
      set(Python3_EXECUTABLE ${py} CACHE FILEPATH "Python interpreter of the spmhd package" FORCE)
      break()
    endif()
  endforeach()
  if(_spmhd_py_rc EQUAL 0)
    find_package(Python3 COMPONENTS Interpreter Development.Module)
  endif()
  if(_spmhd_py_rc EQUAL 0 AND Python3_FOUND)
    string(REPLACE "\n" ";" _spmhd_py_out "${_spmhd_py_out}")
    list(GET _spmhd_py_out 0 SPMHD_PYBIND11_INCLUDE)
    list(GET _spmhd_py_out 1 SPMHD_PETSC4PY_INCLUDE)
    add_subdirectory(python)
    set(SPMHD_HAVE_PYTHON ON)
  else()
    message(WARNING "spmhd: the Python package is not built: no python3 with numpy, h5py, pybind11 and petsc4py "
                    "(bash scripts/install-deps.sh installs them)")
  endif()
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
add_subdirectory(reference)
