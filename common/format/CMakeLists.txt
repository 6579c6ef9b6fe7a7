# ctab_format: the table file format (schemas/table_format.md): its constants
# (table_format.h), the content a table holds (table_content.h) and the
# writer. Standard library only, so runtime tools and tests can write tables
# without the builder. The reader that verifies a file in place is the
# runtime's (runtime/src/table_reader.cc).
add_library(ctab_format STATIC table_writer.cc)
target_link_libraries(ctab_format PUBLIC ctab_atomic_file ctab_common)
