# Makes broken copies of a track folder, one per kind of bad input: OUT/<case>/Spielberg.
function(copy_case case)
  file(REMOVE_RECURSE ${OUT}/${case})
  file(MAKE_DIRECTORY ${OUT}/${case})
  file(COPY ${SRC} DESTINATION ${OUT}/${case})
  set(D ${OUT}/${case}/Spielberg PARENT_SCOPE)
endfunction()

copy_case(bad_yaml)
file(WRITE ${D}/Spielberg_map.yaml "image: Spielberg_map.png\nresolution: [0.05\norigin: 3\n")

copy_case(no_resolution)
file(WRITE ${D}/Spielberg_map.yaml "image: Spielberg_map.png\norigin: [-84.85, -36.30, 0.0]\nnegate: 0\noccupied_thresh: 0.45\nfree_thresh: 0.196\n")

copy_case(bad_image)
file(WRITE ${D}/Spielberg_map.png "this is not a png")

copy_case(missing_image)
file(REMOVE ${D}/Spielberg_map.png)

copy_case(bad_columns)
file(READ ${D}/Spielberg_centerline.csv text)
string(REGEX REPLACE "\n([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)\n" "\n\\1, \\2, \\3\n" text "${text}")
file(WRITE ${D}/Spielberg_centerline.csv "${text}")

copy_case(nan_raceline)
file(READ ${D}/Spielberg_raceline.csv text)
string(REGEX REPLACE "\n([-0-9.e]+);([-0-9.e]+);" "\n\\1;nan;" text "${text}")
file(WRITE ${D}/Spielberg_raceline.csv "${text}")

copy_case(text_field)
file(READ ${D}/Spielberg_centerline.csv text)
string(REGEX REPLACE "\n([-0-9.e]+), " "\nabc, " text "${text}")
file(WRITE ${D}/Spielberg_centerline.csv "${text}")
