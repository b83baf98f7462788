"""Reading and writing the on-disk formats of DESIGN §2, with schema checks and one-line errors."""
