# The wire protocol library: message types, encode/decode, validation. It
# depends on nothing of ours (no GL, no server). Sources arrive with the
# server/protocol work; until then it is a header-only interface.
add_library(obscura_protocol INTERFACE)
target_include_directories(obscura_protocol INTERFACE include)
