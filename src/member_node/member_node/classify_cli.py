"""
``classify IMAGE...``: classify image files with the member robots' camera classifier.

Prints one line per image: path, status, survivor yes/no and confidence, e.g.
``frame.png  hazardous  survivor=no  confidence=0.97``. Works on any PNG or
JPEG that OpenCV reads, not only sim frames. A file that cannot be read gets
an error line on stderr and makes the exit code 1; the other files are still
classified.
"""

from __future__ import annotations

import argparse
import sys

import cv2
from member_node.classifier import classify


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``classify``."""
    parser = argparse.ArgumentParser(
        prog='classify',
        description='Classify camera images: block status (friendly / hazardous), '
                    'survivor seen, and confidence, one line per image.')
    parser.add_argument('images', nargs='+', metavar='IMAGE', help='PNG or JPEG files')
    return parser


def main(argv: list[str] | None = None) -> int:
    """
    Classify every image named on the command line.

    :param argv: arguments without the program name; ``None`` reads ``sys.argv``.
    :return: 0 when every image was classified, 1 when some could not be read.
    """
    args = build_parser().parse_args(argv)
    failed = 0
    for path in args.images:
        bgr = cv2.imread(path, cv2.IMREAD_COLOR)
        if bgr is None:
            sys.stderr.write(f'{path}: error: cannot read as an image (PNG or JPEG)\n')
            failed += 1
            continue
        result = classify(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
        status = 'hazardous' if result.hazardous else 'friendly'
        survivor = 'yes' if result.survivor_seen else 'no'
        sys.stdout.write(f'{path}  {status}  survivor={survivor}  '
                         f'confidence={result.confidence:.2f}\n')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
