// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTWCWriter
 * @brief   writes every time step of an animated mesh into one .twc file
 *
 * The input is a temporal vtkPolyData or vtkUnstructuredGrid whose points move
 * while its cells stay the same (an animated character, a cloth, a crash or FE
 * simulation). Write() reads every time step of it (the writer drives the
 * pipeline through the steps, as vtkExodusIIWriter does), compresses the
 * sequence and writes the file through a temporary name and a rename, so that
 * a failure never leaves a half-written file.
 *
 * A sequence that makes one time segment (up to SegmentLength steps, or half
 * as many again: a remainder shorter than half a segment joins the last one;
 * any, with SegmentLength 0) is gathered in memory and coded at once with
 * twc::encode: a format 1.0 file. A longer one is streamed: the writer asks
 * for the steps one at a time and hands each to twc::StreamEncoder, which
 * codes and writes a time segment of SegmentLength steps as soon as it fills
 * (a format 2.x file), so that memory stays that of a few segments whatever
 * the number of steps.
 * The steps are then read more than once, in order: a first pass when there
 * are data arrays (to find those that change over time) or for a rate or KG
 * error target (twc::RatePlan: the models of every segment, so that the
 * target holds for the whole file), the pass that codes them, and a last
 * pass that measures the errors of the file written (MeasureErrors), segment
 * by segment. A rate target with data arrays that change takes one more
 * first pass (their bytes count in the rate).
 *
 * The compression target is one of: a rate in bits per vertex per frame (the
 * whole file counted), a KG error in percent, a maximum coordinate error, or a
 * quantization step. Point and cell data arrays are stored exactly (all of
 * them by default, see Arrays); their bytes count in the rate.
 *
 * The input is a point set (vtkPolyData, vtkUnstructuredGrid, or another
 * vtkPointSet, written as an unstructured grid). Anything else is refused in
 * RequestData, Write() returning 0, with an error that says what the input is
 * and what to do: a composite dataset (Exodus, glTF, Group Datasets; apply
 * vtkMergeBlocks first: coding each block is for later), image data, a table.
 */
#ifndef vtkTWCWriter_h
#define vtkTWCWriter_h

#include "TWCIOModule.h" // for export macro
#include "vtkWriter.h"

class vtkMultiProcessController;

class TWCIO_EXPORT vtkTWCWriter : public vtkWriter
{
public:
  static vtkTWCWriter* New();
  vtkTypeMacro(vtkTWCWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /** The .twc file to write. */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  enum TargetModes
  {
    TARGET_STEP = 0,      ///< a given quantization step (Step)
    TARGET_RATE = 1,      ///< bits per vertex per frame (Rate), the default
    TARGET_KG_ERROR = 2,  ///< KG error in percent (KGError)
    TARGET_MAX_ERROR = 3, ///< largest coordinate error (MaxError), guaranteed
  };
  ///@{
  /** What the compression aims at; TARGET_RATE by default. */
  vtkSetClampMacro(TargetMode, int, TARGET_STEP, TARGET_MAX_ERROR);
  vtkGetMacro(TargetMode, int);
  ///@}

  ///@{
  /** Target rate in bits per vertex per frame, every byte of the file counted (default 2). */
  vtkSetClampMacro(Rate, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Rate, double);
  ///@}

  ///@{
  /** Target KG error in percent (default 1). */
  vtkSetClampMacro(KGError, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(KGError, double);
  ///@}

  ///@{
  /** Largest error of any decoded coordinate, in coordinate units (default 0.001). */
  vtkSetClampMacro(MaxError, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaxError, double);
  ///@}

  ///@{
  /**
   * Quantization step in coordinate units (default 0.001): every subband is
   * quantized as finely as a uniform grid of that step on the coordinates.
   */
  vtkSetClampMacro(Step, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Step, double);
  ///@}

  enum ArraysModes
  {
    ARRAYS_NONE = 0,   ///< geometry only
    ARRAYS_STATIC = 1, ///< the point and cell arrays that do not change over time
    ARRAYS_ALL = 2,    ///< every point and cell array, time-varying ones included (default)
  };
  ///@{
  /**
   * The point and cell data arrays stored with the geometry, exactly (their
   * bytes count in the rate): ARRAYS_ALL by default, as `twc encode --arrays`.
   */
  vtkSetClampMacro(Arrays, int, ARRAYS_NONE, ARRAYS_ALL);
  vtkGetMacro(Arrays, int);
  ///@}

  ///@{
  /**
   * How the time-varying float arrays are kept, as `twc encode --field`:
   * "lossless" (the default), "rel:E" (every decoded value within E times
   * its component's range over all steps; a streamed write takes the range
   * of each time segment, which keeps the bound), "abs:E" (within E), or
   * "drop". SetFieldBound(name, bound) sets one array's (a point and a cell
   * array of that name both); DefaultFieldBound is that of the others.
   * Integer and static arrays stay exact. A bound that is not one of these
   * fails the write with an error that says so.
   */
  vtkSetStringMacro(DefaultFieldBound);
  vtkGetStringMacro(DefaultFieldBound);
  void SetFieldBound(const char* name, const char* bound);
  void ClearFieldBounds();
  ///@}

  ///@{
  /** Lifting scheme: 0 [2,0], 1 [2,2], 2 [4,2] (default), 3 [6,2]. */
  vtkSetClampMacro(Wavelet, int, 0, 3);
  vtkGetMacro(Wavelet, int);
  ///@}

  enum BandCoders
  {
    BAND_CODER_GROUPED = 0, ///< format 5.0 (the default): faster, the same size
    BAND_CODER_BINARY = 1,  ///< formats 1.0-3.0, which earlier TWC releases read
  };
  ///@{
  /** The entropy coder of the geometry's bands (twc::EncoderOptions::bandCoder). */
  vtkSetClampMacro(BandCoder, int, BAND_CODER_GROUPED, BAND_CODER_BINARY);
  vtkGetMacro(BandCoder, int);
  ///@}

  enum LevelsModes
  {
    LEVELS_DEFAULT = -1, ///< 4, or 7 from 1024 time steps (the paper's choice)
    LEVELS_AUTO = -2,    ///< chosen by the codec's rate-distortion models
  };
  ///@{
  /**
   * Temporal decomposition levels: 1 to 24 (never more than log2 of the
   * number of time steps), LEVELS_DEFAULT (-1, the default: 4, or 7 from 1024
   * steps) or LEVELS_AUTO (-2: the codec's rate-distortion models choose, as
   * `twc encode --levels auto`).
   */
  vtkSetClampMacro(Levels, int, LEVELS_AUTO, 24);
  vtkGetMacro(Levels, int);
  ///@}

  ///@{
  /**
   * What the last successful Write() reached, measured on the file it wrote
   * (all 0 before one): its size in bytes, its rate in bits per vertex per
   * frame (8 bytes / (V T), every byte counted), and the KG error (percent)
   * and largest coordinate error of the sequence the file decodes to,
   * against the input (twc::decode of the bytes written, then
   * twc::compareSequences: the figures `twc compare` gives for the file; a
   * streamed file is decoded a segment at a time with twc::FileDecoder and
   * compared with the steps read once more, twc::ErrorAccumulator).
   * Write() also prints them as a text message (vtkOutputWindow: ParaView's
   * Output Messages). FileBytes and BitsPerVertexPerFrame are the same
   * values as WrittenBytes and WrittenRate.
   */
  vtkGetMacro(WrittenBytes, vtkIdType);
  vtkGetMacro(WrittenRate, double);
  vtkGetMacro(WrittenKGError, double);
  vtkGetMacro(WrittenMaxError, double);
  vtkIdType GetFileBytes() { return this->WrittenBytes; }
  double GetBitsPerVertexPerFrame() { return this->WrittenRate; }
  ///@}

  ///@{
  /**
   * Whether Write() decodes the file it wrote to measure its errors (on by
   * default; the decoding costs a fraction of the encoding). Off, the errors
   * are reported as -1.
   */
  vtkSetMacro(MeasureErrors, vtkTypeBool);
  vtkGetMacro(MeasureErrors, vtkTypeBool);
  vtkBooleanMacro(MeasureErrors, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Time steps per time segment: an input of more than one segment is
   * streamed and written as a format 2.x file of segments of this many steps
   * (the last takes what is left, a remainder shorter than half a segment
   * joining it), each decodable on its own, so that the
   * TWC reader decodes only the segment it shows. 0 codes every step in one
   * segment, gathered in memory (a format 1.0 file, as before segments).
   * The default is the codec's (twc::DefaultSegmentFrames, 64 where that is
   * 0), the segment length `twc encode` uses. Shorter segments cost more
   * bytes at the same error, and no fewer than 2^Levels steps are allowed.
   */
  vtkSetClampMacro(SegmentLength, int, 0, VTK_INT_MAX);
  vtkGetMacro(SegmentLength, int);
  ///@}

  ///@{
  /**
   * Whether an input of more than one segment is streamed (read a step at a
   * time, two to four times over, with memory for a few segments) or gathered
   * in memory and coded at once. Gathering meets the target by a search over
   * the whole file and gives the better file (streamed, a KG error 2-8 %
   * higher at the same rate, measured); streaming is for inputs that do not
   * fit. AUTOMATIC (the default) streams when the coordinates of every step,
   * estimated from the input's current points, would take more than a fifth
   * of the memory the codec may use (TWC_MAX_MEMORY, else half of the memory
   * available), as `twc encode` does; ALWAYS and NEVER decide for it.
   */
  enum StreamingModes
  {
    STREAMING_AUTOMATIC = 0,
    STREAMING_ALWAYS = 1,
    STREAMING_NEVER = 2
  };
  vtkSetClampMacro(Streaming, int, STREAMING_AUTOMATIC, STREAMING_NEVER);
  vtkGetMacro(Streaming, int);
  ///@}

  ///@{
  /**
   * What the last successful Write() did: the time segments it wrote (1 for
   * a sequence gathered in memory) and how many times it read every time
   * step of its input (1 when gathered; 1 to 4 when streamed).
   */
  vtkGetMacro(WrittenSegments, int);
  vtkGetMacro(InputPasses, int);
  /** The pieces of the file written: the ranks that held points under MPI, else 1. */
  vtkGetMacro(WrittenPieces, int);
  ///@}

  vtkTypeBool ProcessRequest(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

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

protected:
  vtkTWCWriter();
  ~vtkTWCWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  void WriteData() override;

  char* FileName = nullptr;
  char* DefaultFieldBound = nullptr;
  int TargetMode = TARGET_RATE;
  int Arrays = ARRAYS_ALL;
  double Rate = 2.0;
  double KGError = 1.0;
  double MaxError = 0.001;
  double Step = 0.001;
  int Wavelet = 2;
  int BandCoder = BAND_CODER_GROUPED;
  int Levels = -1;
  vtkTypeBool MeasureErrors = 1;
  int SegmentLength = 64; // the codec's default, set by the constructor
  int Streaming = STREAMING_AUTOMATIC;
  int NumberOfThreads = 0;
  int WrittenSegments = 0;
  int InputPasses = 0;
  int WrittenPieces = 1;
  double WrittenRate = 0.0;
  vtkIdType WrittenBytes = 0;
  double WrittenKGError = 0.0;
  double WrittenMaxError = 0.0;

private:
  vtkTWCWriter(const vtkTWCWriter&) = delete;
  void operator=(const vtkTWCWriter&) = delete;

  /// The two ways of writing: every step gathered, then twc::encode; or
  /// the steps streamed into twc::StreamEncoder, one per pass of the loop.
  int WriteGathered(vtkInformation* request, vtkInformationVector** inputVector);
  int WriteStreamed(vtkInformation* request, vtkInformationVector** inputVector);
  /// Under MPI: each rank codes its piece, rank 0 writes the file (twcVTKParallel.h).
  int WriteParallel(vtkMultiProcessController* peers);
  /// The Output Messages line and the information properties' values.
  void ReportWritten(std::size_t numPoints, std::size_t numFrames, int levels);

  class vtkInternals;
  vtkInternals* Internals;
};

#endif
