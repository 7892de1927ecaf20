"""python -m zonotrace.cluster batch A.step [B.step] -o OUT.jsonl --workers N [--address ADDR]"""
import sys

from . import main

if __name__ == "__main__":
    sys.exit(main())
