# Independent references (not linked to libspmhd): roberts-reference, the Fourier-Galerkin
# eigenvalue solve of the kinematic Roberts-flow dynamo (dgeev through PETSc's petscblaslapack.h;
# PETSc's pkg-config file does not carry LAPACK, so it is linked here).
find_package(LAPACK REQUIRED)
add_executable(roberts_reference roberts_eigen.cpp)
set_target_properties(roberts_reference PROPERTIES OUTPUT_NAME roberts-reference)
target_link_libraries(roberts_reference PRIVATE PkgConfig::PETSC MPI::MPI_C LAPACK::LAPACK)
target_compile_options(roberts_reference PRIVATE -Wall -Wextra)
