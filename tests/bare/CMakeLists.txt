# make demo on a bare Debian 12 root (mmdebstrap minbase + make, git,
# ca-certificates) in a chroot, as root: the README's Quick start on a fresh
# machine (tests/bare/README.md). Minutes (package install and a full host
# build in the chroot), so it runs alone; the root and the apt archives are
# cached in build/host/bare.
add_test(NAME bare.make_demo_on_debian12_minbase
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_make_demo.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bare)
set_tests_properties(bare.make_demo_on_debian12_minbase PROPERTIES TIMEOUT 3600 RUN_SERIAL TRUE
                     LABELS "bare;slow")
