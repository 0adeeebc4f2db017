"""Course assignments (per-student workbooks, answer keys) and grading of returned workbooks."""
