# cmake -DIN=docs/man/x.1.md -DOUT=x.1.gz -DNAME=x -DSECTION=1 -DMANUAL=... -DVERSION=...
#       -DDATE=... -DGO_MD2MAN=... -DGZIP=... -P manpage.cmake
# One manual page: the Markdown page with go-md2man's title line in front ("% NAME SECTION
# date source manual": the .TH line), turned into roff, then gzip -9n (no file name or time in
# the gzip header, as Debian wants).
file(READ "${IN}" body)
string(TOUPPER "${NAME}" upper)
get_filename_component(dir "${OUT}" DIRECTORY)
file(MAKE_DIRECTORY "${dir}")
set(md "${dir}/${NAME}.${SECTION}.title.md")
set(roff "${dir}/${NAME}.${SECTION}")
file(WRITE "${md}" "% ${upper} ${SECTION} \"${DATE}\" \"catenaryd ${VERSION}\" \"${MANUAL}\"\n\n${body}")
execute_process(COMMAND "${GO_MD2MAN}" -in "${md}" -out "${roff}" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "go-md2man failed on ${IN}: ${err}")
endif()
execute_process(COMMAND "${GZIP}" -9n -c "${roff}" OUTPUT_FILE "${OUT}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gzip failed on ${roff}")
endif()
