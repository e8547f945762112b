# pip builds the wheel in a fresh isolated environment each time, so the include folders of Eigen (cmeel-eigen)
# and pybind11 move between two `pip install .`: every compile command changes and ninja rebuilds every object
# although nothing changed. Their headers are copied to a fixed place in the build folder instead, a file only
# when its content differs (so an unchanged header keeps its timestamp, whatever the new environment's are), and
# the commands stay the same: a second install reuses the first one's objects. (scikit-build-core clears
# <build>/CMakeFiles when the environment moves, which is why fpid's targets live in subfolders: their objects
# are kept.)

# Copies the folder `src` to <build>/stable-include/<name> and sets `out_var` to the copy.
function(fpid_stable_copy out_var src name)
  set(dst ${CMAKE_BINARY_DIR}/stable-include/${name})
  file(GLOB_RECURSE _files RELATIVE ${src} ${src}/*)
  foreach(_f IN LISTS _files)
    get_filename_component(_dir ${dst}/${_f} DIRECTORY)
    file(MAKE_DIRECTORY ${_dir})
    file(COPY_FILE ${src}/${_f} ${dst}/${_f} ONLY_IF_DIFFERENT)
  endforeach()
  set(${out_var} ${dst} PARENT_SCOPE)
endfunction()

# The imported target `target` (an INTERFACE target whose include folders are one folder) reads its headers from
# a stable copy instead.
function(fpid_use_stable_includes target name)
  get_target_property(_inc ${target} INTERFACE_INCLUDE_DIRECTORIES)
  list(LENGTH _inc _n)
  if(CMAKE_VERSION VERSION_LESS 3.21)  # file(COPY_FILE ... ONLY_IF_DIFFERENT)
    return()
  endif()
  if(NOT _n EQUAL 1 OR NOT IS_DIRECTORY "${_inc}")
    message(STATUS "fpid: ${target} has include folders ${_inc}; building against them where they are")
    return()
  endif()
  fpid_stable_copy(_copy "${_inc}" ${name})
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_copy}")
endfunction()
