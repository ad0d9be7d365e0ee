// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTWCReader
 * @brief   reads a .twc file as a temporal vtkPolyData or vtkUnstructuredGrid
 *
 * Publishes the file's time values (TIME_STEPS, TIME_RANGE) and answers a
 * time request with the nearest step. The file is decoded once, at the first
 * request for data, and kept: moving through time afterwards costs a shallow
 * copy. Every step shares the same cell arrays (same objects, same MTime), so
 * consumers see that the connectivity does not change; only the points do.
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

  /** 1 if the file starts with the .twc magic number, else 0. */
  static int CanReadFile(const char* fileName);

  ///@{
  /** What the file holds, once its information is read (UpdateInformation). */
  vtkGetMacro(NumberOfLevels, int);
  vtkGetMacro(NumberOfStoredFrames, vtkIdType);
  vtkGetMacro(FileRate, double);
  ///@}

  /** How many times the file was decoded (each decode is a full pass). */
  vtkGetMacro(NumberOfDecodes, int);

protected:
  vtkTWCReader();
  ~vtkTWCReader() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestDataObject(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int DetailLevels = -1;
  int NumberOfLevels = 0;
  vtkIdType NumberOfStoredFrames = 0;
  double FileRate = 0.0;
  int NumberOfDecodes = 0;

private:
  vtkTWCReader(const vtkTWCReader&) = delete;
  void operator=(const vtkTWCReader&) = delete;

  /// Reads the file's bytes and header when the name or the file changed;
  /// false (with an error reported) if it cannot be read.
  bool LoadFile();

  class vtkInternals;
  vtkInternals* Internals;
};

#endif
