"""The built-in test catalogue: one family file per family (see sumo_apf/io/catalogue_file.py)."""
