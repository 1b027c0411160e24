# obscura_embed_files(TARGET <target> NAME <function> BASE_DIR <dir> FILES <files...>)
# Generates a .cpp that defines
#   std::span<const obscura::EmbeddedFile> <function>();
# holding every file's contents, so binaries need no files at run time.
# Regenerated whenever one of the files changes.
set(OBSCURA_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/EmbedFilesScript.cmake)

function(obscura_embed_files)
    cmake_parse_arguments(ARG "" "TARGET;NAME;BASE_DIR" "FILES" ${ARGN})
    set(out ${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}.cpp)
    set(abs_files "")
    foreach(f ${ARG_FILES})
        list(APPEND abs_files ${ARG_BASE_DIR}/${f})
    endforeach()
    string(REPLACE ";" "|" files_arg "${ARG_FILES}")
    add_custom_command(OUTPUT ${out}
        COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAME=${ARG_NAME} -DBASE_DIR=${ARG_BASE_DIR}
                "-DFILES=${files_arg}" -P ${OBSCURA_EMBED_SCRIPT}
        DEPENDS ${abs_files} ${OBSCURA_EMBED_SCRIPT}
        COMMENT "Embedding ${ARG_NAME}"
        VERBATIM)
    target_sources(${ARG_TARGET} PRIVATE ${out})
endfunction()
