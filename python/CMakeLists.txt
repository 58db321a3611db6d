# The Python module `granvox` (pybind11): python/module.cpp (the module, tensors),
# python/packing.cpp (granvox.Packing) and python/workflows.cpp (the library's workflows). It
# links the compiled instances (src/, built as position-independent code for it) and calls the
# library's workflows, as the CLI does (no CLI header). Built into <build>/python/, where the tests import it from; installed
# where the interpreter finds it (GRANVOX_PYTHON_INSTALL_DIR, relative to the install prefix).
pybind11_add_module(granvox_python MODULE NO_EXTRAS module.cpp packing.cpp workflows.cpp)
set_target_properties(granvox_python PROPERTIES
    OUTPUT_NAME granvox
    LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python")
target_link_libraries(granvox_python PRIVATE granvox::io)
# Not QUICK: the scenes' inline members (energy, gradient) compiled here must not be -O0 copies
# that the linker may pick over the instances' (granvox_target_setup).
granvox_target_setup(granvox_python)

# Debian's interpreter looks in <prefix>/lib/python3/dist-packages (/usr) and
# <prefix>/lib/python3.X/dist-packages (/usr/local); others in lib/python3.X/site-packages.
if(NOT DEFINED GRANVOX_PYTHON_INSTALL_DIR)
    execute_process(COMMAND "${Python_EXECUTABLE}" -c
        "import sys; print(int(any(p.endswith('dist-packages') for p in sys.path)))"
        OUTPUT_VARIABLE _debian OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_debian)
        set(_dir "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages")
    else()
        set(_dir "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages")
    endif()
    set(GRANVOX_PYTHON_INSTALL_DIR "${_dir}" CACHE STRING
        "Where cmake --install puts the Python module, relative to CMAKE_INSTALL_PREFIX")
endif()
install(TARGETS granvox_python LIBRARY DESTINATION "${GRANVOX_PYTHON_INSTALL_DIR}"
        COMPONENT python)
