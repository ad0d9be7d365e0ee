// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTemporalWaveletQuantizer
 * @brief   quantizes wavelet coefficients for a rate or error target, as the codec would
 *
 * The input is the output of vtkTemporalWaveletFilter (Forward): a coefficient
 * frame per time step. The filter reads every step, chooses the quantization
 * steps of the 3(N+1) subbands for the target exactly as the .twc encoder
 * does (it runs twc::encode, so the bit allocation and rate control are the
 * codec's own), quantizes and dequantizes the coefficients with them, and
 * outputs the dequantized coefficients at the same time values. Inverting
 * them (vtkTemporalWaveletFilter, Inverse) gives the sequence a .twc file
 * written with the same settings decodes to, before any file is written.
 *
 * Field data on every output step:
 *   "TWCSteps"            (N+1 tuples of 3: the step of each band and coordinate)
 *   "TWCSubbandBytes"     (N+1 values: the coded size of each band)
 *   "TWCSubbandRate"      (N+1 values: each band's share of the rate, bits per vertex per frame)
 *   "TWCRate"             (the whole file's rate in bits per vertex per frame, connectivity included)
 *   "TWCPredictedKGError" (KG error predicted from the coefficient errors and the
 *                          bands' synthesis gains, without inverting)
 *   "TWCKGError", "TWCMaxError" (the exact KG error and largest coordinate error
 *                          of the reconstruction against the sequence below)
 *   "TWCQuantizedFrom"    ("input points" when the points the forward transform
 *                          passed on still transform into these coefficients, so
 *                          that the steps are exactly a writer's on the original;
 *                          else "reconstruction", the inverse of the coefficients)
 *
 * The input must be a point set (vtkPolyData, vtkUnstructuredGrid, or another
 * vtkPointSet such as a structured grid). Anything else is refused in
 * RequestData with an error that says what the input is and what to do: a
 * composite dataset (Exodus, glTF, Group Datasets; apply vtkMergeBlocks
 * first: coding each block is for later), image data, a table.
 */
#ifndef vtkTemporalWaveletQuantizer_h
#define vtkTemporalWaveletQuantizer_h

#include "TWCFiltersModule.h" // for export macro
#include "vtkPassInputTypeAlgorithm.h"

class TWCFILTERS_EXPORT vtkTemporalWaveletQuantizer : public vtkPassInputTypeAlgorithm
{
public:
  static vtkTemporalWaveletQuantizer* New();
  vtkTypeMacro(vtkTemporalWaveletQuantizer, vtkPassInputTypeAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum TargetModes
  {
    TARGET_STEP = 0,      ///< a given quantization step
    TARGET_RATE = 1,      ///< bits per vertex per frame, the default
    TARGET_KG_ERROR = 2,  ///< KG error in percent
    TARGET_MAX_ERROR = 3, ///< largest coordinate error
  };
  ///@{
  /** What the quantization aims at; TARGET_RATE by default. */
  vtkSetClampMacro(TargetMode, int, TARGET_STEP, TARGET_MAX_ERROR);
  vtkGetMacro(TargetMode, int);
  ///@}

  ///@{
  /** Target rate in bits per vertex per frame of the whole file (default 2). */
  vtkSetClampMacro(Rate, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Rate, double);
  ///@}

  ///@{
  /** Target KG error in percent (default 1). */
  vtkSetClampMacro(KGError, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(KGError, double);
  ///@}

  ///@{
  /** Largest error of any reconstructed coordinate, in coordinate units (default 0.001). */
  vtkSetClampMacro(MaxError, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaxError, double);
  ///@}

  ///@{
  /** Quantization step in coordinate units (default 0.001). */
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
  /** What the last update achieved (also in the output's field data). */
  vtkGetMacro(AchievedRate, double);
  vtkGetMacro(PredictedKGError, double);
  vtkGetMacro(AchievedKGError, double);
  ///@}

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
  vtkTemporalWaveletQuantizer();
  ~vtkTemporalWaveletQuantizer() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int TargetMode = TARGET_RATE;
  int Arrays = ARRAYS_ALL;
  double Rate = 2.0;
  double KGError = 1.0;
  double MaxError = 0.001;
  double Step = 0.001;
  double AchievedRate = 0.0;
  double PredictedKGError = 0.0;
  double AchievedKGError = 0.0;
  int NumberOfThreads = 0;

private:
  vtkTemporalWaveletQuantizer(const vtkTemporalWaveletQuantizer&) = delete;
  void operator=(const vtkTemporalWaveletQuantizer&) = delete;


  class vtkInternals;
  vtkInternals* Internals;
};

#endif
