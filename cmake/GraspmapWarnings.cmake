# graspmap_set_warnings(target): the project's warning flags, applied to its own targets only, as errors
# unless GRASPMAP_WARNINGS_AS_ERRORS=OFF (e.g. a newer compiler with new warnings). Third-party headers
# come in as SYSTEM includes (imported targets, graspmap_pcl, graspmap_octomap, xxhash), so their
# warnings are not reported; a false positive of GCC inside our code is silenced where it occurs
# (#pragma GCC diagnostic around that function, with the reason), never for the whole build.
function(graspmap_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wfloat-conversion)
  if(GRASPMAP_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
