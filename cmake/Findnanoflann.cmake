#[=======================================================================[.rst:
Findnanoflann
-------------

Finds the header-only nanoflann k-d tree library (``nanoflann.hpp``) and
provides the imported INTERFACE target ``nanoflann::nanoflann``.

Installed next to ``pdemConfig.cmake`` so that the package config's
``find_dependency(nanoflann)`` works for consumers too.

Search order:

1. ``nanoflann::nanoflann`` already exists (a parent project made it): use it.
2. nanoflann's own CMake package config, if one is installed (upstream
   installs ``nanoflannConfig.cmake``; some distribution packages do, others
   ship only the header).
3. The bare header ``nanoflann.hpp`` on the include path (``nanoflann_ROOT``
   or ``CMAKE_PREFIX_PATH`` may point at its prefix); the version is read
   from ``NANOFLANN_VERSION`` in the header.

Result variables: ``nanoflann_FOUND``, ``nanoflann_VERSION``,
``nanoflann_INCLUDE_DIR`` (cache, only set by step 3).
#]=======================================================================]

include(FindPackageHandleStandardArgs)

set(_nanoflann_location "")

if(TARGET nanoflann::nanoflann)
  set(_nanoflann_location "nanoflann::nanoflann (already defined)")
else()
  # The nested find_package overwrites this module's nanoflann_FIND_* request
  # variables, which find_package_handle_standard_args reads below.
  set(_nanoflann_request VERSION VERSION_EXACT QUIETLY REQUIRED)
  foreach(_nanoflann_v IN LISTS _nanoflann_request)
    if(DEFINED nanoflann_FIND_${_nanoflann_v})
      set(_nanoflann_saved_${_nanoflann_v} "${nanoflann_FIND_${_nanoflann_v}}")
    endif()
  endforeach()
  find_package(nanoflann CONFIG QUIET)
  foreach(_nanoflann_v IN LISTS _nanoflann_request)
    if(DEFINED _nanoflann_saved_${_nanoflann_v})
      set(nanoflann_FIND_${_nanoflann_v} "${_nanoflann_saved_${_nanoflann_v}}")
      unset(_nanoflann_saved_${_nanoflann_v})
    else()
      unset(nanoflann_FIND_${_nanoflann_v})
    endif()
  endforeach()
  unset(_nanoflann_request)
  unset(_nanoflann_v)
  if(TARGET nanoflann::nanoflann)
    set(_nanoflann_location "${nanoflann_DIR}")
  endif()
endif()

if(NOT _nanoflann_location)
  find_path(nanoflann_INCLUDE_DIR
    NAMES nanoflann.hpp
    DOC "Directory containing nanoflann.hpp")
  mark_as_advanced(nanoflann_INCLUDE_DIR)
  if(nanoflann_INCLUDE_DIR)
    set(_nanoflann_location "${nanoflann_INCLUDE_DIR}")
    # #define NANOFLANN_VERSION 0x142  ->  1.4.2 (one hex digit per part)
    file(STRINGS "${nanoflann_INCLUDE_DIR}/nanoflann.hpp" _nanoflann_define
      REGEX "^#[ \t]*define[ \t]+NANOFLANN_VERSION[ \t]+0x[0-9A-Fa-f]+")
    if(_nanoflann_define MATCHES "0x([0-9A-Fa-f]+)([0-9A-Fa-f])([0-9A-Fa-f])")
      math(EXPR _nanoflann_major "0x${CMAKE_MATCH_1}")
      math(EXPR _nanoflann_minor "0x${CMAKE_MATCH_2}")
      math(EXPR _nanoflann_patch "0x${CMAKE_MATCH_3}")
      set(nanoflann_VERSION "${_nanoflann_major}.${_nanoflann_minor}.${_nanoflann_patch}")
      unset(_nanoflann_major)
      unset(_nanoflann_minor)
      unset(_nanoflann_patch)
    endif()
    unset(_nanoflann_define)
  endif()
endif()

find_package_handle_standard_args(nanoflann
  REQUIRED_VARS _nanoflann_location
  VERSION_VAR nanoflann_VERSION)

if(nanoflann_FOUND AND NOT TARGET nanoflann::nanoflann)
  add_library(nanoflann::nanoflann INTERFACE IMPORTED)
  set_target_properties(nanoflann::nanoflann PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${nanoflann_INCLUDE_DIR}")
endif()

unset(_nanoflann_location)
