# The private Python module fpid_core._core: one bindings file per area, each with its register_<area>.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
fpid_use_stable_includes(pybind11::pybind11_headers pybind11)
file(GLOB FPID_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core ${FPID_BINDINGS})
target_link_libraries(_core PRIVATE fpid)
target_compile_definitions(_core PRIVATE FPID_VERSION="${SKBUILD_PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION fpid_core)
