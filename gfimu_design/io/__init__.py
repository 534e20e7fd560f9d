"""Input and output at the edges: quantities with units, the fields people type, TOML and CSV
files, and the names, labels and units of every key and column the tool writes.

Everything here turns what people type into the SI inputs of the layers below, or names
what they read; no relation of the paper is computed here.
"""
