"""Reports: figures (matplotlib lives only here), the HTML report, CSV and JSON data."""
