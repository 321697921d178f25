# Error, Result, Status, CATRA_CHECK, CATRA_TRY: the types every folder shares.
catra_header_library(catra_base engine/base)
