/**
 * A QR code of a text as the dark modules of its matrix (pure: the sheet draws them as SVG
 * rectangles). Error correction M (15 %): a printed link still scans when a little smudged.
 */
import qrcode from 'qrcode-generator';

export interface QrMatrix {
  /** Modules per side. */
  size: number;
  /** [row, column] of every dark module. */
  dark: [number, number][];
}

export function qrMatrix(text: string): QrMatrix {
  const qr = qrcode(0, 'M');
  qr.addData(text);
  qr.make();
  const size = qr.getModuleCount();
  const dark: [number, number][] = [];
  for (let r = 0; r < size; r++) for (let c = 0; c < size; c++) if (qr.isDark(r, c)) dark.push([r, c]);
  return { size, dark };
}
