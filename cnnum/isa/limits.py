"""How many entries each table of a program may hold: what its operands and the image's
fields can reach. The assembler refuses the first declaration past a limit, the image
writer and loader any table longer than it."""

from __future__ import annotations

POOL_LIMIT = 128         # constant-pool entries an 8-bit num/lamc field can reach
LAYER_LIMIT = 254        # layer indices a layer operand may name (0..253)

# table -> (most entries, why)
TABLES = {
    "templates": (256, "template operands and network layers hold 8-bit indices"),
    "networks": (256, "network operands hold 8-bit indices"),
    "ports": (255, "port operands hold 8-bit indices"),
    "pool": (POOL_LIMIT, "number operands hold 7-bit constant-pool indices"),
    "labels": (65535, "the image's symbol count is 16 bits"),
    "layers": (LAYER_LIMIT, "layer operands hold 8-bit indices"),
}


def over(table: str, count: int) -> str | None:
    """Why ``count`` entries do not fit ``table`` (None: they fit)."""
    limit, why = TABLES[table]
    if count <= limit:
        return None
    return f"{count} {table}; an image holds at most {limit} {table} ({why})"
