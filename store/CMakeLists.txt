# store: the AP map store (paper Sections 3.2 and 4.1; docs/store.md). SQLite is
# the embedded default, PostgreSQL (libpq) the shared backend; both from Debian
# (libsqlite3-dev, libpq-dev).
find_package(SQLite3 REQUIRED)
find_package(PostgreSQL REQUIRED)

peeploc_add_library(store SOURCES
  src/map_store.cc
  src/change_detection.cc
  src/locate.cc
  src/map_json.cc
  src/sqlite_backend.cc
  src/postgres_backend.cc)
target_link_libraries(peeploc_store
  PUBLIC peeploc::core peeploc::estimators
  PRIVATE peeploc::analysis SQLite::SQLite3 PostgreSQL::PostgreSQL yaml-cpp)
set_property(GLOBAL APPEND PROPERTY PEEPLOC_APP_LIBS peeploc::store)
