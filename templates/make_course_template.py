"""Regenerate templates/course_template.xlsx, the example instructor template.

A template is any .xlsx with a sheet named "Cover" holding the defined names
Cover_case_title and Cover_generated (bem_sheet fills them); everything else in it
(other sheets, styles, column widths, text) is kept as it is.

    python3 templates/make_course_template.py
"""

from pathlib import Path

from openpyxl import Workbook
from openpyxl.styles import Alignment, Font, PatternFill
from openpyxl.workbook.defined_name import DefinedName


def main() -> None:
    wb = Workbook()
    ws = wb.active
    ws.title = "Cover"
    ws["A1"] = "Wind Energy Engineering: rotor aerodynamics assignment"
    ws["A1"].font = Font(bold=True, size=16, color="1F4E79")
    ws["A3"] = "Case"
    ws["B3"] = "(filled in by bem_sheet)"
    ws["A4"] = "Generated"
    ws["B4"] = "(filled in by bem_sheet)"
    for c in ("A3", "A4"):
        ws[c].font = Font(bold=True)
    ws["A6"] = ("Work through Table 2 of the BEM.Basic sheet: each column is one equation of "
                "Swift (2011). Then turn the refinements on, one at a time, in BEM.Refined.")
    ws["A6"].alignment = Alignment(wrap_text=True, vertical="top")
    ws.merge_cells("A6:F9")
    ws["A11"] = "Instructor: ______________________    Course: ______________"
    ws.column_dimensions["A"].width = 18
    ws.column_dimensions["B"].width = 60
    for row in ws["A1:F1"]:
        for c in row:
            c.fill = PatternFill("solid", fgColor="DDEBF7")
    wb.defined_names["Cover_case_title"] = DefinedName("Cover_case_title",
                                                       attr_text="'Cover'!$B$3")
    wb.defined_names["Cover_generated"] = DefinedName("Cover_generated", attr_text="'Cover'!$B$4")
    notes = wb.create_sheet("Notes")
    notes["A1"] = "Marking notes (kept from the template)"
    out = Path(__file__).with_name("course_template.xlsx")
    wb.save(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
