# Assembles the dashboard (README.md "How it is built and served"): `cmake -DSRC=... -DOUT=...
# -DUPLOT=... -DEXAMPLES=... -P assemble.cmake`. There is no bundler: the page is plain ES
# modules, so assembling is copying the sources, uPlot's ESM build, CSS and licence, and the
# repository's examples with an index of their names and the URDF files of examples/robots/.
# OUT is rebuilt from scratch, so a file removed from src/ does not linger in the build or the
# install.
foreach(var SRC OUT UPLOT EXAMPLES)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "assemble.cmake needs -D${var}=...")
  endif()
endforeach()
foreach(file dist/uPlot.esm.js dist/uPlot.min.css LICENSE)
  if(NOT EXISTS "${UPLOT}/${file}")
    message(FATAL_ERROR "${UPLOT}/${file} is missing: run `npm ci` in server/dashboard "
                        "(scripts/setup.sh does)")
  endif()
endforeach()

file(REMOVE_RECURSE "${OUT}")
file(COPY "${SRC}/" DESTINATION "${OUT}")
file(COPY "${UPLOT}/dist/uPlot.esm.js" "${UPLOT}/dist/uPlot.min.css"
     DESTINATION "${OUT}/assets/vendor")
file(COPY "${UPLOT}/LICENSE" DESTINATION "${OUT}/assets/vendor/uPlot")

# The examples, and [{"file", "name"}] of them for the submit page's picker.
file(GLOB examples "${EXAMPLES}/*.json")
list(SORT examples)
set(index "[]")
set(i 0)
foreach(example IN LISTS examples)
  get_filename_component(file "${example}" NAME)
  file(READ "${example}" text)
  string(JSON name ERROR_VARIABLE no_name GET "${text}" name)
  if(no_name)
    set(name "${file}")
  endif()
  string(JSON entry SET "{}" file "\"${file}\"")
  # The name is free text: escape it as a JSON string before it goes in.
  string(REPLACE "\\" "\\\\" name "${name}")
  string(REPLACE "\"" "\\\"" name "${name}")
  string(JSON entry SET "${entry}" name "\"${name}\"")
  string(JSON index SET "${index}" ${i} "${entry}")
  math(EXPR i "${i} + 1")
  file(COPY "${example}" DESTINATION "${OUT}/assets/examples")
endforeach()
file(WRITE "${OUT}/assets/examples/index.json" "${index}\n")

# The URDF files the examples name by "urdf_file" (relative to the example, e.g.
# robots/ur5.urdf): the submit page fetches them from here and inlines them as "urdf", since the
# daemon takes only inline URDF text.
file(GLOB robots "${EXAMPLES}/robots/*.urdf")
if(robots)
  file(COPY ${robots} DESTINATION "${OUT}/assets/examples/robots")
endif()
