cmake_minimum_required(VERSION 3.18)
project(spmhd VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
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

add_library(spmhd ${SPMHD_LIB_SOURCES})
target_include_directories(spmhd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(spmhd PUBLIC PkgConfig::PETSC PkgConfig::HDF5 MPI::MPI_CXX MPI::MPI_C
                      SUNDIALS::arkode SUNDIALS::nvecpetsc)
target_compile_options(spmhd PRIVATE -Wall -Wextra -Wno-unused-parameter)
if(SPMHD_SANITIZE)
  target_compile_options(spmhd INTERFACE ${SPMHD_SANITIZE_FLAGS})
  target_link_options(spmhd INTERFACE ${SPMHD_SANITIZE_FLAGS})
endif()
# No MPI C++ bindings (a consumer linking through spmhd.pc must not need libmpi_cxx).
target_compile_definitions(spmhd PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)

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

# Install: headers, library, driver, CMake package (find_package(spmhd) -> spmhd::spmhd) and spmhd.pc.
set(SPMHD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/spmhd)
install(TARGETS spmhd EXPORT spmhdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS spmhd_driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/spmhd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT spmhdTargets NAMESPACE spmhd:: DESTINATION ${SPMHD_CMAKE_DIR})
configure_package_config_file(cmake/spmhdConfig.cmake.in ${CMAKE_BINARY_DIR}/spmhdConfig.cmake
                              INSTALL_DESTINATION ${SPMHD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/spmhdConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/spmhdConfig.cmake ${CMAKE_BINARY_DIR}/spmhdConfigVersion.cmake DESTINATION ${SPMHD_CMAKE_DIR})
# spmhd.pc finds the prefix from its own location, so it is right for any --prefix.
file(RELATIVE_PATH SPMHD_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" SPMHD_PC_TO_PREFIX ${SPMHD_PC_TO_PREFIX})
configure_file(cmake/spmhd.pc.in ${CMAKE_BINARY_DIR}/spmhd.pc.in @ONLY)
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/spmhd.pc INPUT ${CMAKE_BINARY_DIR}/spmhd.pc.in)
install(FILES ${CMAKE_BINARY_DIR}/spmhd.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
