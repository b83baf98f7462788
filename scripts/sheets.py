"""What the contact-sheet scripts share (storey-sheet.py, wrong-floor.py): a labelled tile."""

from __future__ import annotations

import cv2
import numpy as np

TILE = (240, 180)


def label_tile(img: np.ndarray, text: str) -> np.ndarray:
    """`img` resized to TILE with `text` on a black band across its top."""
    img = cv2.resize(img, TILE, interpolation=cv2.INTER_AREA)
    cv2.rectangle(img, (0, 0), (TILE[0], 18), (0, 0, 0), -1)
    cv2.putText(img, text, (4, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    return img
