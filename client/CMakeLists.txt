# Client library, native client and CLI live here (they depend on protocol/
# only, never on server/). Filled in by the thin-client work.
