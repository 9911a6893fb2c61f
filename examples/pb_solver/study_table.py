"""The Markdown table the accuracy studies print: each row on stderr as it is measured, then
the whole table on stdout."""
import sys


def progress(row):
    print(" | ".join(row), file=sys.stderr, flush=True)


def print_table(head, rows):
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for row in rows:
        print("| " + " | ".join(row) + " |")
