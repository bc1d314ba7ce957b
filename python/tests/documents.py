"""What the Python tests share about result documents."""

import math


def as_file(doc):
    """A result's summary as its JSON file holds it: a missing number (NaN), like an infinite
    one, is written null (and json.dumps' NaN read back by json.loads is one too)."""
    if isinstance(doc, dict):
        return {k: as_file(v) for k, v in doc.items()}
    if isinstance(doc, list):
        return [as_file(v) for v in doc]
    if isinstance(doc, float) and not math.isfinite(doc):
        return None
    return doc
