# PACS access (docs/pacs.md): DICOMweb over Boost.Beast, DIMSE through
# DCMTK's dcmnet, the series cache. Its own library: the render core stays
# free of networking, the session layer only sees PacsService.
find_package(Boost 1.74 REQUIRED)
add_library(obscura_pacs STATIC)
# Only the server's headers (Result.h), not the render library.
target_include_directories(obscura_pacs PUBLIC include PRIVATE .)
target_link_libraries(obscura_pacs PUBLIC obscura_protocol Boost::headers spdlog::spdlog
    PRIVATE obscura_warnings OpenSSL::Crypto ${DCMTK_LIBRARIES})
target_include_directories(obscura_pacs SYSTEM PRIVATE ${DCMTK_INCLUDE_DIRS})
target_compile_definitions(obscura_pacs PUBLIC BOOST_ASIO_NO_DEPRECATED)
target_sources(obscura_pacs PRIVATE
    pacs/DicomWebClient.cpp
    pacs/DimseClient.cpp
    pacs/HttpClient.cpp
    pacs/Multipart.cpp
    pacs/PacsConfig.cpp
    pacs/PacsService.cpp
    pacs/QidoJson.cpp
)
# The sessions answer search_studies and open_series through PacsService.
target_link_libraries(obscura_server PUBLIC obscura_pacs)
