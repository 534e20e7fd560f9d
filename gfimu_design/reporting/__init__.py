"""Studies and reports: study files (TOML) that name the tables to compute, the requirement
sheet, the self-contained HTML page with its SVG plots, and the report folder."""
