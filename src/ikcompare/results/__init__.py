"""The results files of a comparison: typed rows, and their CSV form."""
