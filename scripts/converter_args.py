"""The command line the converters (scripts/convert_*.py) share."""
import argparse
import os


def parse_converter_args(doc, options):
    """Parses DATA_DIR OUT_DIR and the converter's own `options` ({flag:
    add_argument keywords}); creates OUT_DIR. The description is the first line
    of the converter's docstring `doc`."""
    p = argparse.ArgumentParser(description=doc.split("\n")[0])
    p.add_argument("data_dir")
    p.add_argument("out_dir")
    for flag, keywords in options.items():
        p.add_argument(flag, **keywords)
    a = p.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    return a
