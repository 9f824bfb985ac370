"""results/validation.md: the validation's sections that exist, in the order
given (workflow/rules/validation.smk lists them)."""
from __future__ import annotations

from pathlib import Path

__all__ = ["REPORT_TITLE", "validation_report"]

REPORT_TITLE = "# Validation, speed against error, stability"


def validation_report(sections: list[Path]) -> tuple[str, list[Path]]:
    """(the report's text, the sections found) of the Markdown ``sections``;
    a missing one is left out (its target has not been run)."""
    text = [REPORT_TITLE, "",
            "Regenerate: `snakemake --cores 2 validation`, `snakemake --cores 2 speed_vs_error`, "
            "`snakemake --cores 2 stability` (config/validation.yaml); the full-size flume: "
            "`snakemake --cores 2 full_flume_validation`, its flow through the run "
            "`snakemake --cores 2 flume_history`, its variants "
            "`snakemake --cores 2 full_flume_sensitivity`; then `snakemake --cores 2 validation` "
            "gathers the sections made into this report.", ""]
    found = [Path(p) for p in sections if Path(p).exists()]
    text += [p.read_text() for p in found]
    return "\n".join(text), found
