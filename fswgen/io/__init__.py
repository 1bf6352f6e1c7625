"""The file layer: CSV tables, atomic writes, YAML loading. The bottom layer: imports no other stage."""
