// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTWCReader
 * @brief   reads a .twc file as a temporal vtkPolyData or vtkUnstructuredGrid
 *
 * Publishes the file's time values (TIME_STEPS, TIME_RANGE) and answers a
 * time request with the nearest step. The file stays open (twc::FileDecoder):
 * UpdateInformation reads its header, time values, cells and index only, and
 * a request for a time decodes the time segment that holds that step, and
 * nothing else. The last SegmentCacheSize segments decoded are kept (least
 * recently used dropped first), so that stepping through a file in either
 * direction decodes each segment once, and moving within a segment costs a
 * shallow copy. A format 1.x file, or a 2.x file of one segment, is one
 * segment: it is decoded once, at the first request for data, and kept.
 * Every step of every segment shares the same cell arrays (same objects,
 * same MTime), so consumers see that the connectivity does not change; only
 * the points do.
 *
 * DetailLevels decodes the approximation and that many detail levels only
 * (coarse first): the sequence at 1/2^(N-k) of its frame rate, faster to
 * decode and lighter to hold, at the time values of the frames it keeps.
 *
 * The output also carries field data "TWCRate" (the file's bits per vertex
 * per frame), "TWCOriginalFrame" (the index of the stored frame shown) and
 * "TWCRenumbered" (1 if the file was written with its points renumbered, so
 * that point ids differ from the original's).
 */
#ifndef vtkTWCReader_h
#define vtkTWCReader_h

#include "TWCIOModule.h" // for export macro
#include "vtkDataObjectAlgorithm.h"

class TWCIO_EXPORT vtkTWCReader : public vtkDataObjectAlgorithm
{
public:
  static vtkTWCReader* New();
  vtkTypeMacro(vtkTWCReader, vtkDataObjectAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /** The .twc file to read. */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /**
   * Detail levels to decode: -1 (default) all of them, the full frame rate;
   * k from 0 to the file's levels N: 1/2^(N-k) of the frame rate. Values
   * above N decode everything.
   */
  vtkSetClampMacro(DetailLevels, int, -1, 24);
  vtkGetMacro(DetailLevels, int);
  ///@}

  ///@{
  /**
   * How many decoded time segments the reader keeps, at least 1 (default 2):
   * the segment shown and the one shown before it, so that playing forward
   * or backward, or a filter that asks for neighbouring times across a
   * segment boundary, decodes each segment once. Each segment kept holds its
   * frames decoded: (segment length) x (points) x 12 bytes for float
   * coordinates, 24 for double, plus the data arrays. Lowering the value
   * drops the oldest segments at the next update.
   */
  vtkSetClampMacro(SegmentCacheSize, int, 1, VTK_INT_MAX);
  vtkGetMacro(SegmentCacheSize, int);
  ///@}

  /** 1 if the file starts with the .twc magic number, else 0. */
  static int CanReadFile(const char* fileName);

  ///@{
  /** What the file holds, once its information is read (UpdateInformation). */
  vtkGetMacro(NumberOfLevels, int);
  vtkGetMacro(NumberOfStoredFrames, vtkIdType);
  vtkGetMacro(FileRate, double);
  /** Its time segments (1 for a format 1.x file) and their length in frames (0 for one segment). */
  vtkGetMacro(NumberOfSegments, int);
  vtkGetMacro(SegmentLength, vtkIdType);
  /**
   * Its spatial pieces (1 but for a format 4.x file, twc encode --pieces):
   * each rank of a parallel run decodes its share of them.
   */
  vtkGetMacro(NumberOfFilePieces, int);
  ///@}

  /**
   * How many time segments the reader decoded since it was made (a 1.x file
   * is one segment: stepping through all of it is one decode).
   */
  vtkGetMacro(NumberOfDecodes, int);
  /** How many decoded segments are held now. */
  int GetNumberOfCachedSegments() const;

  ///@{
  /**
   * Threads the codec runs on: 0 (the default) every core, on the
   * application's SMP backend, or on STDThread where that is the Sequential
   * one (Debian's ParaView starts on it); 1 the calling thread only; N at
   * most N. The result does not depend on it, byte for byte.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Runs the data request with NumberOfThreads.
  vtkTypeBool ProcessRequest(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

protected:
  vtkTWCReader();
  ~vtkTWCReader() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestDataObject(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int DetailLevels = -1;
  int SegmentCacheSize = 2;
  int NumberOfLevels = 0;
  vtkIdType NumberOfStoredFrames = 0;
  double FileRate = 0.0;
  int NumberOfSegments = 0;
  vtkIdType SegmentLength = 0;
  int NumberOfDecodes = 0;
  int NumberOfThreads = 0;
  int NumberOfFilePieces = 1;

private:
  vtkTWCReader(const vtkTWCReader&) = delete;
  void operator=(const vtkTWCReader&) = delete;

  /// Opens the share of the file's pieces of rank `piece` of `numPieces`.
  bool OpenShare(int piece, int numPieces);

  /// Opens the file (header, times, cells, index) when the name or the file
  /// changed; false (with an error reported) if it cannot be read.
  bool LoadFile();

  class vtkInternals;
  vtkInternals* Internals;
};

#endif
