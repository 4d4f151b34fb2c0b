"""Report writers: results.json, report.html (and, later, the signed PDF)."""
