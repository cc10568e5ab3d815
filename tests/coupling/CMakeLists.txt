# The coupling example (examples/coupling) built against this build installed into a prefix, run on 2 ranks;
# the spmhd.pc of that prefix compiles and links a one-file program.
add_test(NAME coupling.install_example
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/coupling.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}/examples/coupling
                 ${MPIEXEC_EXECUTABLE} ${CMAKE_CXX_COMPILER})
set_tests_properties(coupling.install_example PROPERTIES PROCESSORS 2 TIMEOUT 900 LABELS sanitize)
