# Run at every build (cmake -P): writes OUT with the current `git describe`,
# touching it only when the text changes, so a new commit re-links but does
# not recompile the project. Inputs: SRC (source dir), OUT.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE describe
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT describe)
  set(describe "unknown")
endif()
set(text "// Generated at build time by cmake/write_version.cmake.\n#include \"granrheo/version.hpp\"\nnamespace granrheo {\nconst char* const kGitDescribe = \"${describe}\";\n}  // namespace granrheo\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
