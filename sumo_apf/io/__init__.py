"""Files in and out: scenario files (TOML) and CSV reports."""
