// SPDX-License-Identifier: BSD-3-Clause
// VTK pipeline tests of the TWC modules against a mock temporal source that
// counts the time steps it is asked for:
//   gather       one update of a filter asks for each step exactly once; moving
//                through time afterwards asks for none
//   roundtrip    forward -> inverse gives the input back, arrays passed, times kept
//   subbands     the coefficient frames name their band, level and kind
//   quantize     forward -> quantize -> inverse -> error: the KG error the error
//                filter measures is the quantizer's, the rate near the target
//   fanout       the error filter's reference is also the transform's input: the
//                error is still measured against the right reference steps
//   writer       write, then read back: same times, one decode for all steps,
//                cells shared, point and cell arrays exact, reduced frame rate,
//                CanReadFile
//   errors       the failures users meet are reported in words
//   progress     the writer, the reader and the filters report progress (their
//                ProgressEvent) that never steps back and ends at 1, in many
//                steps; the writer's figures are those of its file; the
//                encoder's own fractions are printed, and said if they step back
//   stream       more steps than a segment: the writer streams them (each step
//                asked once per pass, 1 to 4 passes as the target and the arrays
//                need), writes a 2.x file of segments that meets its target,
//                its figures are the file's; the reader decodes one segment per
//                new segment shown, keeps SegmentCacheSize of them, shares the
//                cells across segments, gives the arrays exactly and a reduced
//                frame rate; a broken step fails in words and leaves no file
// Usage: twc_vtk_tests CASE WORKDIR
#include "vtkTWCReader.h"
#include "vtkTWCWriter.h"
#include "vtkTemporalErrorFilter.h"
#include "vtkTemporalWaveletFilter.h"
#include "vtkTemporalWaveletQuantizer.h"

#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcFormat.h"
#include "twcMetrics.h"
#include "twcVTKSequence.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataAlgorithm.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace
{

int Failures = 0;

#define CHECK(cond)                                                                                \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      std::fprintf(stderr, "FAILED %s:%d: %s\n", __FILE__, __LINE__, #cond);                       \
      ++Failures;                                                                                  \
    }                                                                                              \
  } while (0)

/// A deforming triangulated grid of NX x NY points over T time steps at
/// uneven times, with a time-varying point array and a static cell array.
/// Counts how often each step is produced.
class MockTemporalSource : public vtkPolyDataAlgorithm
{
public:
  static MockTemporalSource* New();
  vtkTypeMacro(MockTemporalSource, vtkPolyDataAlgorithm);

  int NumberOfSteps = 37;
  int ChangeCellsAtStep = -1; // drop a triangle from this step on (a broken sequence)
  int OutlierAtStep = -1;     // put point 5 at x = 1e30 in this step (a stray value)
  std::map<int, int> Requests;

  double Time(int k) const { return 0.5 * k + 0.01 * k * k; }
  int TotalRequests() const
  {
    int n = 0;
    for (const auto& r : this->Requests)
    {
      n += r.second;
    }
    return n;
  }
  bool EachStepOnce() const
  {
    if (static_cast<int>(this->Requests.size()) != this->NumberOfSteps)
    {
      return false;
    }
    for (const auto& r : this->Requests)
    {
      if (r.second != 1)
      {
        return false;
      }
    }
    return true;
  }
  /// The position of point (i, j) at step k.
  static void Position(int i, int j, int k, double x[3])
  {
    const double t = 0.2 * k;
    x[0] = i + 0.3 * std::sin(t + 0.2 * j);
    x[1] = j + 0.2 * std::cos(0.7 * t + 0.3 * i);
    x[2] = 0.5 * std::sin(0.5 * i + t) * std::cos(0.4 * j - 0.3 * t);
  }
  static constexpr int NX = 12, NY = 9;

protected:
  MockTemporalSource() { this->SetNumberOfInputPorts(0); }

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector* out) override
  {
    std::vector<double> times;
    for (int k = 0; k < this->NumberOfSteps; ++k)
    {
      times.push_back(this->Time(k));
    }
    vtkInformation* info = out->GetInformationObject(0);
    info->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(), this->NumberOfSteps);
    const double range[2] = { times.front(), times.back() };
    info->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
    return 1;
  }

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* out) override
  {
    vtkInformation* info = out->GetInformationObject(0);
    int k = 0;
    if (info->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    {
      const double t = info->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
      for (int s = 0; s < this->NumberOfSteps; ++s)
      {
        if (std::abs(this->Time(s) - t) < std::abs(this->Time(k) - t))
        {
          k = s;
        }
      }
    }
    ++this->Requests[k];
    vtkPolyData* output = vtkPolyData::GetData(info);
    vtkNew<vtkPoints> points; // float, as most animation data
    vtkNew<vtkFloatArray> temperature;
    temperature->SetName("Temperature");
    for (int j = 0; j < NY; ++j)
    {
      for (int i = 0; i < NX; ++i)
      {
        double x[3];
        Position(i, j, k, x);
        if (k == this->OutlierAtStep && j * NX + i == 5)
        {
          x[0] = 1e30;
        }
        points->InsertNextPoint(x);
        temperature->InsertNextValue(static_cast<float>(100 * k + i + 0.5 * j));
      }
    }
    vtkNew<vtkCellArray> polys;
    vtkNew<vtkIntArray> material;
    material->SetName("Material");
    for (int j = 0; j + 1 < NY; ++j)
    {
      for (int i = 0; i + 1 < NX; ++i)
      {
        const vtkIdType a = j * NX + i, b = a + 1, c = a + NX, d = c + 1;
        const vtkIdType t1[3] = { a, b, d }, t2[3] = { a, d, c };
        polys->InsertNextCell(3, t1);
        material->InsertNextValue(i % 3);
        if (!(this->ChangeCellsAtStep >= 0 && k >= this->ChangeCellsAtStep && i == 0 && j == 0))
        {
          polys->InsertNextCell(3, t2);
          material->InsertNextValue(j % 2);
        }
      }
    }
    output->SetPoints(points);
    output->SetPolys(polys);
    output->GetPointData()->AddArray(temperature);
    output->GetCellData()->AddArray(material);
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), this->Time(k));
    return 1;
  }
};
vtkStandardNewMacro(MockTemporalSource);

/// Collects the error messages an algorithm reports.
struct ErrorLog
{
  explicit ErrorLog(vtkObject* object)
  {
    this->Callback->SetClientData(this);
    this->Callback->SetCallback([](vtkObject*, unsigned long, void* self, void* message) {
      static_cast<ErrorLog*>(self)->Text += static_cast<const char*>(message);
    });
    object->AddObserver(vtkCommand::ErrorEvent, this->Callback);
  }
  bool Has(const std::string& words) const { return this->Text.find(words) != std::string::npos; }
  vtkNew<vtkCallbackCommand> Callback;
  std::string Text;
};

double Field(vtkDataObject* data, const char* name, int tuple = 0)
{
  vtkDataArray* array = data->GetFieldData()->GetArray(name);
  return array ? array->GetTuple1(tuple) : std::nan("");
}

double Seconds(std::chrono::steady_clock::time_point since)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

vtkPolyData* Output(vtkAlgorithm* algorithm)
{
  return vtkPolyData::SafeDownCast(algorithm->GetOutputDataObject(0));
}

int TestGather()
{
  vtkNew<MockTemporalSource> source;
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  forward->Update();
  CHECK(source->EachStepOnce());
  std::printf("gather: %d steps, %d requests in one update\n", source->NumberOfSteps,
    source->TotalRequests());
  for (int k = source->NumberOfSteps - 1; k >= 0; --k)
  {
    forward->UpdateTimeStep(source->Time(k));
    CHECK(Output(forward)->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) ==
      source->Time(k));
  }
  CHECK(source->EachStepOnce()); // animating costs no more requests
  // A property change recomputes from the cached steps.
  forward->SetWavelet(vtkTemporalWaveletFilter::WAVELET_2_2);
  forward->UpdateTimeStep(source->Time(3));
  CHECK(source->EachStepOnce());
  // A change upstream gathers again, each step once more.
  source->Modified();
  forward->Update();
  CHECK(source->TotalRequests() == 2 * source->NumberOfSteps);
  return 0;
}

int TestRoundTrip()
{
  vtkNew<MockTemporalSource> source;
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkTemporalWaveletFilter> inverse;
  inverse->SetDirectionToInverse();
  inverse->SetInputConnection(forward->GetOutputPort());
  inverse->UpdateInformation();
  vtkInformation* info = inverse->GetOutputInformation(0);
  CHECK(info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()) == source->NumberOfSteps);
  double worst = 0;
  for (int k = 0; k < source->NumberOfSteps; ++k)
  {
    inverse->UpdateTimeStep(source->Time(k));
    vtkPolyData* out = Output(inverse);
    CHECK(out->GetNumberOfPoints() == MockTemporalSource::NX * MockTemporalSource::NY);
    for (vtkIdType p = 0; p < out->GetNumberOfPoints(); ++p)
    {
      double x[3], y[3];
      out->GetPoint(p, y);
      MockTemporalSource::Position(static_cast<int>(p % MockTemporalSource::NX),
        static_cast<int>(p / MockTemporalSource::NX), k, x);
      for (int c = 0; c < 3; ++c)
      {
        worst = std::max(worst, std::abs(x[c] - y[c]));
      }
    }
    vtkDataArray* temperature = out->GetPointData()->GetArray("Temperature");
    CHECK(temperature && temperature->GetTuple1(0) == 100.0 * k);
    CHECK(out->GetCellData()->GetArray("Material"));
    CHECK(!out->GetPointData()->GetArray("Coefficients"));
    CHECK(!out->GetFieldData()->GetArray("TWCBand"));
  }
  std::printf("roundtrip: largest coordinate difference %.3g\n", worst);
  CHECK(worst < 1e-5); // float coordinates
  CHECK(source->EachStepOnce());
  return 0;
}

int TestSubbands()
{
  vtkNew<MockTemporalSource> source; // 37 steps: levels 4, bands 3 2 5 9 18
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  const int expectedBand[] = { 0, 4, 3, 4, 2, 4, 3, 4, 1, 4, 3, 4, 2, 4, 3, 4, 0 };
  for (int k = 0; k < 17; ++k)
  {
    forward->UpdateTimeStep(source->Time(k));
    vtkPolyData* out = Output(forward);
    CHECK(Field(out, "TWCLevels") == 4);
    CHECK(Field(out, "TWCWavelet") == 2);
    CHECK(Field(out, "TWCBand") == expectedBand[k]);
    const int band = expectedBand[k];
    CHECK(Field(out, "TWCLevel") == (band == 0 ? 4 : 4 - band + 1));
    auto* kind = vtkStringArray::SafeDownCast(out->GetFieldData()->GetAbstractArray("TWCKind"));
    CHECK(kind && kind->GetValue(0) == (band == 0 ? "approximation" : "detail"));
    vtkDataArray* c = out->GetPointData()->GetArray("Coefficients");
    CHECK(c && c->GetNumberOfComponents() == 3 && c->GetDataType() == VTK_FLOAT);
    // The points are those of the input step the coefficient stands for.
    double x[3], y[3];
    out->GetPoint(5, y);
    MockTemporalSource::Position(5, 0, k, x);
    CHECK(std::abs(x[0] - y[0]) < 1e-6);
  }
  return 0;
}

int TestQuantize()
{
  vtkNew<MockTemporalSource> source;
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkTemporalWaveletQuantizer> quantizer;
  quantizer->SetInputConnection(forward->GetOutputPort());
  quantizer->SetArrays(vtkTemporalWaveletQuantizer::ARRAYS_NONE); // the rate is the geometry's
  quantizer->SetRate(6);
  vtkNew<vtkTemporalWaveletFilter> inverse;
  inverse->SetDirectionToInverse();
  inverse->SetInputConnection(quantizer->GetOutputPort());
  // The reference is a second, separate source: no fan-out here.
  vtkNew<MockTemporalSource> reference;
  vtkNew<vtkTemporalErrorFilter> error;
  error->SetInputConnection(inverse->GetOutputPort());
  error->SetReferenceConnection(reference->GetOutputPort());
  const auto t0 = std::chrono::steady_clock::now();
  error->UpdateTimeStep(source->Time(10));
  std::printf("quantize: rate %.4f bpvf, KG %.5f %% (predicted %.5f %%), error filter KG %.5f %%, "
              "%.3f s\n",
    quantizer->GetAchievedRate(), quantizer->GetAchievedKGError(),
    quantizer->GetPredictedKGError(), error->GetKGErrorValue(), Seconds(t0));
  CHECK(source->EachStepOnce());
  CHECK(reference->EachStepOnce());
  CHECK(std::abs(quantizer->GetAchievedRate() - 6) < 0.3);
  CHECK(quantizer->GetAchievedKGError() > 0);
  CHECK(std::abs(error->GetKGErrorValue() / quantizer->GetAchievedKGError() - 1) < 1e-3);
  CHECK(std::abs(quantizer->GetPredictedKGError() / quantizer->GetAchievedKGError() - 1) < 0.5);
  vtkPolyData* out = Output(error);
  CHECK(out->GetPointData()->GetArray("Error")->GetNumberOfComponents() == 3);
  CHECK(out->GetPointData()->GetArray("ErrorMagnitude"));
  CHECK(Field(out, "KGError") == error->GetKGErrorValue());
  CHECK(Field(Output(quantizer), "TWCRate") == quantizer->GetAchievedRate());
  CHECK(Output(quantizer)->GetFieldData()->GetArray("TWCSteps")->GetNumberOfTuples() == 5);
  auto* from = vtkStringArray::SafeDownCast(
    Output(quantizer)->GetFieldData()->GetAbstractArray("TWCQuantizedFrom"));
  CHECK(from && from->GetValue(0) == "input points");
  {
    // Quantized coefficients are no longer the transform of the points they
    // travel with: a second quantizer works from their reconstruction.
    vtkNew<vtkTemporalWaveletQuantizer> again;
    again->SetInputConnection(quantizer->GetOutputPort());
    again->SetArrays(vtkTemporalWaveletQuantizer::ARRAYS_NONE);
    again->SetRate(6);
    again->UpdateTimeStep(source->Time(10));
    auto* from2 = vtkStringArray::SafeDownCast(
      Output(again)->GetFieldData()->GetAbstractArray("TWCQuantizedFrom"));
    CHECK(from2 && from2->GetValue(0) == "reconstruction");
    std::printf("quantize: requantized from the reconstruction: %.4f bpvf, KG %.5f %%\n",
      again->GetAchievedRate(), again->GetAchievedKGError());
    CHECK(std::abs(again->GetAchievedRate() - 6) < 0.3);
  }
  // A finer target: less error. Only the quantizer runs again.
  const double coarser = error->GetKGErrorValue();
  quantizer->SetRate(12);
  error->UpdateTimeStep(source->Time(10));
  CHECK(source->EachStepOnce());
  CHECK(error->GetKGErrorValue() < coarser);
  // Targets in error terms are met.
  quantizer->SetTargetMode(vtkTemporalWaveletQuantizer::TARGET_MAX_ERROR);
  quantizer->SetMaxError(0.002);
  error->UpdateTimeStep(source->Time(0));
  std::printf("quantize: max error target 0.002 gives %.5g\n", error->GetMaxErrorValue());
  CHECK(error->GetMaxErrorValue() <= 0.002 + 1e-5); // the codec bounds it against its float input
  quantizer->SetTargetMode(vtkTemporalWaveletQuantizer::TARGET_KG_ERROR);
  quantizer->SetKGError(0.5);
  error->UpdateTimeStep(source->Time(0));
  std::printf("quantize: KG target 0.5 %% gives %.5g %%\n", error->GetKGErrorValue());
  CHECK(error->GetKGErrorValue() <= 0.5 * 1.02);
  return 0;
}

int TestFanOut()
{
  // The transform reads the source, and so does the error filter: both
  // requests land in the source's one output information.
  vtkNew<MockTemporalSource> source;
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkTemporalWaveletQuantizer> quantizer;
  quantizer->SetInputConnection(forward->GetOutputPort());
  quantizer->SetArrays(vtkTemporalWaveletQuantizer::ARRAYS_NONE); // the rate is the geometry's
  quantizer->SetRate(6);
  vtkNew<vtkTemporalWaveletFilter> inverse;
  inverse->SetDirectionToInverse();
  inverse->SetInputConnection(quantizer->GetOutputPort());
  vtkNew<vtkTemporalErrorFilter> error;
  error->SetInputConnection(inverse->GetOutputPort());
  error->SetReferenceConnection(source->GetOutputPort());
  error->Update();
  std::printf("fanout: KG %.5f %% against the quantizer's %.5f %%, %d requests of %d steps\n",
    error->GetKGErrorValue(), quantizer->GetAchievedKGError(), source->TotalRequests(),
    source->NumberOfSteps);
  CHECK(std::abs(error->GetKGErrorValue() / quantizer->GetAchievedKGError() - 1) < 1e-3);
  // A shared source is walked once by each of the four filters that gather
  // (cached filters in between pass the time asked downstream on to it, so
  // that the error filter's request for its reference is not overwritten),
  // plus at most one step asked again where two requests crossed.
  CHECK(source->TotalRequests() <= 4 * source->NumberOfSteps + 1);
  return 0;
}

int TestWriter(const std::string& work)
{
  const std::string file = work + "/mock.twc";
  std::remove(file.c_str());
  vtkNew<MockTemporalSource> source;
  vtkNew<vtkTWCWriter> writer;
  writer->SetInputConnection(source->GetOutputPort());
  writer->SetFileName(file.c_str());
  // First the geometry alone at a rate; the arrays (a float per point and
  // step) would take far more than 6 bits per vertex per frame.
  writer->SetArrays(vtkTWCWriter::ARRAYS_NONE);
  writer->SetRate(6);
  CHECK(writer->Write() == 1);
  CHECK(source->EachStepOnce());
  std::printf("writer: %lld bytes, %.4f bpvf\n", static_cast<long long>(writer->GetWrittenBytes()),
    writer->GetWrittenRate());
  CHECK(std::abs(writer->GetWrittenRate() - 6) < 0.3);
  CHECK(vtkTWCReader::CanReadFile(file.c_str()) == 1);
  {
    std::ofstream(work + "/not.twc") << "# not a twc file\n";
  }
  CHECK(vtkTWCReader::CanReadFile((work + "/not.twc").c_str()) == 0);
  CHECK(vtkTWCReader::CanReadFile((work + "/missing.twc").c_str()) == 0);

  vtkNew<vtkTWCReader> reader;
  reader->SetFileName(file.c_str());
  reader->UpdateInformation();
  vtkInformation* info = reader->GetOutputInformation(0);
  const int n = info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  CHECK(n == source->NumberOfSteps);
  const double* times = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  for (int k = 0; k < n; ++k)
  {
    CHECK(times[k] == source->Time(k));
  }
  CHECK(info->Get(vtkStreamingDemandDrivenPipeline::TIME_RANGE())[1] == source->Time(n - 1));
  CHECK(reader->GetNumberOfDecodes() == 0); // information alone decodes nothing

  vtkCellArray* polys = nullptr;
  vtkMTimeType polysTime = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k)
  {
    reader->UpdateTimeStep(source->Time(k) + 0.01); // nearest step
    vtkPolyData* out = Output(reader);
    CHECK(out && out->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) == source->Time(k));
    CHECK(out->GetNumberOfPoints() == MockTemporalSource::NX * MockTemporalSource::NY);
    CHECK(out->GetNumberOfCells() == 2 * (MockTemporalSource::NX - 1) * (MockTemporalSource::NY - 1));
    if (k == 0)
    {
      polys = out->GetPolys();
      polysTime = polys->GetMTime();
    }
    CHECK(out->GetPolys() == polys && polys->GetMTime() == polysTime);
    CHECK(Field(out, "TWCOriginalFrame") == k);
  }
  std::printf("reader: %d steps in %.4f s, %d decode(s)\n", n, Seconds(t0),
    reader->GetNumberOfDecodes());
  CHECK(reader->GetNumberOfDecodes() == 1);

  // The error against the source is the one the writer's target aimed at.
  vtkNew<vtkTemporalErrorFilter> error;
  error->SetInputConnection(reader->GetOutputPort());
  error->SetReferenceConnection(source->GetOutputPort());
  error->Update();
  std::printf("reader: KG error of the file %.5f %%\n", error->GetKGErrorValue());
  CHECK(error->GetKGErrorValue() > 0 && error->GetKGErrorValue() < 5);
  CHECK(reader->GetNumberOfDecodes() == 1);

  // With the arrays, for a KG target: they come back exactly.
  const std::string withArrays = work + "/mock_arrays.twc";
  writer->SetFileName(withArrays.c_str());
  writer->SetArrays(vtkTWCWriter::ARRAYS_ALL);
  writer->SetTargetMode(vtkTWCWriter::TARGET_KG_ERROR);
  writer->SetKGError(0.5);
  CHECK(writer->Write() == 1);
  std::printf("writer: with arrays, KG target 0.5 %%: %.4f bpvf\n", writer->GetWrittenRate());
  {
    vtkNew<vtkTWCReader> arraysReader;
    arraysReader->SetFileName(withArrays.c_str());
    for (int k : { 0, 13, n - 1 })
    {
      arraysReader->UpdateTimeStep(source->Time(k));
      vtkPolyData* out = Output(arraysReader);
      vtkDataArray* temperature = out->GetPointData()->GetArray("Temperature");
      vtkDataArray* material = out->GetCellData()->GetArray("Material");
      CHECK(temperature && temperature->GetDataType() == VTK_FLOAT);
      CHECK(material && material->GetDataType() == VTK_INT);
      if (temperature && material)
      {
        CHECK(temperature->GetTuple1(7) == static_cast<float>(100 * k + 7));
        CHECK(temperature->GetTuple1(MockTemporalSource::NX + 1) ==
          static_cast<float>(100 * k + 1 + 0.5));
        CHECK(material->GetTuple1(0) == 0 && material->GetTuple1(2) == 1);
      }
    }
  }

  // A reduced frame rate: 1 detail level of 4 keeps frames 0, 8, 16, 24, 32.
  reader->SetDetailLevels(1);
  reader->UpdateInformation();
  CHECK(info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()) == 5);
  CHECK(info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS())[2] == source->Time(16));
  reader->UpdateTimeStep(source->Time(17));
  CHECK(Field(Output(reader), "TWCOriginalFrame") == 16);
  CHECK(reader->GetNumberOfDecodes() == 2);
  // The error filter compares the reduced sequence with the frames it stands for.
  error->Update();
  std::printf("reader: KG error at 1/8 of the frame rate %.5f %%\n", error->GetKGErrorValue());
  CHECK(error->GetKGErrorValue() > 0 && error->GetKGErrorValue() < 10);
  return 0;
}

/// The writer warns, with the point and the step, about a coordinate far
/// outside the other points, and still writes the file.
int TestOutlier(const std::string& work)
{
  const std::string file = work + "/outlier.twc";
  vtkNew<MockTemporalSource> source;
  source->OutlierAtStep = 3;
  vtkNew<vtkTWCWriter> writer;
  writer->SetInputConnection(source->GetOutputPort());
  writer->SetFileName(file.c_str());
  writer->SetArrays(vtkTWCWriter::ARRAYS_NONE);
  writer->SetTargetMode(vtkTWCWriter::TARGET_KG_ERROR);
  std::string warnings;
  vtkNew<vtkCallbackCommand> callback;
  callback->SetClientData(&warnings);
  callback->SetCallback([](vtkObject*, unsigned long, void* text, void* message) {
    *static_cast<std::string*>(text) += static_cast<const char*>(message);
  });
  writer->AddObserver(vtkCommand::WarningEvent, callback);
  CHECK(writer->Write() == 1);
  std::printf("outlier: %s", warnings.c_str());
  CHECK(warnings.find("Point 5 of time step 3 has x = 1e+30") != std::string::npos);
  CHECK(warnings.find("1 coordinate lies that far out") != std::string::npos);
  // No warning on the same sequence without it.
  source->OutlierAtStep = -1;
  source->Modified();
  warnings.clear();
  CHECK(writer->Write() == 1);
  CHECK(warnings.empty());
  return 0;
}

int TestErrors(const std::string& work)
{
  {
    vtkNew<MockTemporalSource> source;
    source->ChangeCellsAtStep = 3;
    vtkNew<vtkTemporalWaveletFilter> forward;
    forward->SetInputConnection(source->GetOutputPort());
    ErrorLog log(forward);
    forward->Update();
    std::printf("errors: %s", log.Text.c_str());
    CHECK(log.Has("frame 3") && log.Has("same points and cells"));
    // After the error, a fixed input is gathered again from the start.
    source->ChangeCellsAtStep = -1;
    source->Modified();
    forward->Update();
    CHECK(Output(forward)->GetPointData()->GetArray("Coefficients"));
  }
  {
    vtkNew<MockTemporalSource> source;
    vtkNew<vtkTemporalWaveletFilter> inverse;
    inverse->SetDirectionToInverse();
    inverse->SetInputConnection(source->GetOutputPort());
    ErrorLog log(inverse);
    inverse->Update();
    std::printf("errors: %s", log.Text.c_str());
    CHECK(log.Has("holds no wavelet coefficients"));
  }
  {
    vtkNew<MockTemporalSource> source;
    vtkNew<vtkTemporalWaveletFilter> forward;
    forward->SetInputConnection(source->GetOutputPort());
    forward->SetLevels(9);
    ErrorLog log(forward);
    forward->Update();
    std::printf("errors: %s", log.Text.c_str());
    CHECK(log.Has("at most 5 wavelet levels"));
  }
  {
    vtkNew<MockTemporalSource> source;
    vtkNew<vtkTWCWriter> writer;
    writer->SetInputConnection(source->GetOutputPort());
    writer->SetFileName((work + "/no/such/folder/x.twc").c_str());
    ErrorLog log(writer);
    CHECK(writer->Write() == 0);
    std::printf("errors: %s", log.Text.c_str());
    CHECK(log.Has("Cannot"));
  }
  {
    std::ofstream(work + "/broken.twc") << "\x89TWC\r\n\x1a\n garbage";
    vtkNew<vtkTWCReader> reader;
    reader->SetFileName((work + "/broken.twc").c_str());
    ErrorLog log(reader);
    reader->Update();
    std::printf("errors: %s", log.Text.c_str());
    CHECK(log.Has("Cannot read"));
  }
  return 0;
}

/// Records the progress values an algorithm reports, execution by
/// execution (StartEvent to EndEvent). A filter downstream of another runs
/// it once per step it asks for: each of those runs is an execution.
struct ProgressLog
{
  explicit ProgressLog(vtkAlgorithm* object)
    : Object(object)
  {
    this->Callback->SetClientData(this);
    this->Callback->SetCallback([](vtkObject*, unsigned long event, void* self, void* amount) {
      auto& runs = static_cast<ProgressLog*>(self)->Runs;
      if (event == vtkCommand::StartEvent || runs.empty())
      {
        runs.emplace_back();
      }
      if (event == vtkCommand::ProgressEvent)
      {
        runs.back().push_back(*static_cast<double*>(amount));
      }
    });
    for (unsigned long event : { vtkCommand::StartEvent, vtkCommand::ProgressEvent })
    {
      this->Tags.push_back(object->AddObserver(event, this->Callback));
    }
  }
  ~ProgressLog()
  {
    for (unsigned long tag : this->Tags)
    {
      this->Object->RemoveObserver(tag);
    }
  }
  ProgressLog(const ProgressLog&) = delete;
  ProgressLog& operator=(const ProgressLog&) = delete;

  /// Every execution never steps back and ends at 1; the first (the one
  /// that does the work) moves through at least `steps` distinct values.
  bool Good(const char* what, std::size_t steps) const
  {
    bool good = !this->Runs.empty();
    std::size_t distinct = 0;
    for (std::size_t r = 0; r < this->Runs.size(); ++r)
    {
      const std::vector<double>& values = this->Runs[r];
      for (std::size_t i = 0; i < values.size(); ++i)
      {
        if (i > 0 && values[i] < values[i - 1])
        {
          std::fprintf(stderr, "%s: execution %zu: progress %g after %g\n", what, r, values[i],
            values[i - 1]);
          good = false;
        }
        if (r == 0)
        {
          distinct += (i == 0 || values[i] != values[i - 1]) ? 1 : 0;
        }
      }
      if (values.empty() || values.back() != 1.0)
      {
        std::fprintf(stderr, "%s: execution %zu does not end at 1\n", what, r);
        good = false;
      }
    }
    std::printf("progress: %s: %zu execution(s), the first in %zu distinct values\n", what,
      this->Runs.size(), distinct);
    return good && distinct >= steps;
  }
  void Clear() { this->Runs.clear(); }

  vtkAlgorithm* Object;
  std::vector<unsigned long> Tags;
  vtkNew<vtkCallbackCommand> Callback;
  std::vector<std::vector<double>> Runs;
};

int TestProgress(const std::string& work)
{
  vtkNew<MockTemporalSource> source;
  const std::size_t T = static_cast<std::size_t>(source->NumberOfSteps);

  // The encoder's own fractions, as the VTK classes receive them (the
  // classes clamp them; this says whether they need to).
  for (int autoLevels = 0; autoLevels < 2; ++autoLevels)
  {
    source->Update();
    std::vector<vtkPointSet*> frames;
    std::vector<vtkSmartPointer<vtkPolyData>> kept;
    std::vector<double> times;
    for (std::size_t k = 0; k < T; ++k)
    {
      source->UpdateTimeStep(source->Time(static_cast<int>(k)));
      vtkNew<vtkPolyData> copy;
      copy->DeepCopy(Output(source));
      kept.emplace_back(copy);
      frames.push_back(copy);
      times.push_back(source->Time(static_cast<int>(k)));
    }
    twc::Sequence seq = twc::fromVTKDatasets(frames, times);
    seq.keepArrays(twc::ArraySelection::None);
    twc::EncoderOptions options;
    options.rate = 6;
    options.autoLevels = autoLevels != 0;
    std::vector<double> fractions;
    options.progress = [&fractions](double f) { fractions.push_back(f); };
    twc::encode(seq, options);
    int backwards = 0;
    for (std::size_t i = 1; i < fractions.size(); ++i)
    {
      backwards += fractions[i] < fractions[i - 1] ? 1 : 0;
    }
    std::printf("progress: twc::encode (%s levels): %zu fractions, %d step(s) back%s\n",
      autoLevels ? "auto" : "default", fractions.size(), backwards,
      backwards ? " (clamped by the VTK classes)" : "");
    for (double f : fractions)
    {
      CHECK(f >= 0 && f <= 1);
    }
  }
  source->Requests.clear();

  const std::string file = work + "/progress.twc";
  vtkNew<vtkTWCWriter> writer;
  writer->SetInputConnection(source->GetOutputPort());
  writer->SetFileName(file.c_str());
  writer->SetArrays(vtkTWCWriter::ARRAYS_NONE);
  writer->SetRate(6);
  writer->SetLevels(vtkTWCWriter::LEVELS_AUTO);
  {
    ProgressLog log(writer);
    CHECK(writer->Write() == 1);
    CHECK(log.Good("writer", T / 2));
  }
  // The figures are the file's: its size, 8 bytes / (V T), and the errors
  // of what it decodes to.
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  const long long size = static_cast<long long>(in.tellg());
  const std::size_t V = MockTemporalSource::NX * MockTemporalSource::NY;
  std::printf("progress: writer: %lld bytes, %.6f bpvf, KG %.6f %%, max error %.6g\n",
    static_cast<long long>(writer->GetFileBytes()), writer->GetBitsPerVertexPerFrame(),
    writer->GetWrittenKGError(), writer->GetWrittenMaxError());
  CHECK(writer->GetFileBytes() == size);
  CHECK(writer->GetWrittenBytes() == size);
  CHECK(std::abs(writer->GetBitsPerVertexPerFrame() - 8.0 * size / (V * T)) < 1e-12);
  CHECK(writer->GetWrittenKGError() > 0 && writer->GetWrittenMaxError() > 0);

  vtkNew<vtkTWCReader> reader;
  reader->SetFileName(file.c_str());
  {
    ProgressLog log(reader);
    reader->UpdateTimeStep(source->Time(3));
    CHECK(log.Good("reader", 3));
  }
  vtkNew<vtkTemporalErrorFilter> error;
  error->SetInputConnection(reader->GetOutputPort());
  error->SetReferenceConnection(source->GetOutputPort());
  vtkNew<vtkTemporalWaveletFilter> forward;
  forward->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkTemporalWaveletQuantizer> quantizer;
  quantizer->SetInputConnection(forward->GetOutputPort());
  quantizer->SetArrays(vtkTemporalWaveletQuantizer::ARRAYS_NONE);
  quantizer->SetRate(6);
  {
    ProgressLog log(error);
    error->UpdateTimeStep(source->Time(0));
    CHECK(log.Good("Temporal Error", T / 2));
    // The error filter's figures are the writer's.
    CHECK(std::abs(error->GetKGErrorValue() / writer->GetWrittenKGError() - 1) < 1e-9);
    CHECK(std::abs(error->GetMaxErrorValue() - writer->GetWrittenMaxError()) < 1e-12);
  }
  {
    ProgressLog logForward(forward);
    ProgressLog logQuantizer(quantizer);
    quantizer->UpdateTimeStep(source->Time(0));
    CHECK(logForward.Good("Temporal Wavelet Transform", T / 2));
    CHECK(logQuantizer.Good("Temporal Wavelet Quantizer", T / 2));
    // A change of the quantizer's own target: no gathering, still monotonic.
    logQuantizer.Clear();
    quantizer->SetRate(4);
    quantizer->UpdateTimeStep(source->Time(0));
    CHECK(logQuantizer.Good("Temporal Wavelet Quantizer again", 3));
  }
  return 0;
}

/// Every step asked for exactly `times` times.
bool EachStep(const MockTemporalSource* source, int times)
{
  if (static_cast<int>(source->Requests.size()) != source->NumberOfSteps)
  {
    return false;
  }
  for (const auto& r : source->Requests)
  {
    if (r.second != times)
    {
      return false;
    }
  }
  return true;
}

int TestStream(const std::string& work)
{
  vtkNew<MockTemporalSource> source;
  source->NumberOfSteps = 150;
  const int T = source->NumberOfSteps, L = 32;
  // 150 = 4 x 32 + 22: a remainder of half a segment or more is a segment of its own.
  const int segments = T / L + (2 * (T % L) >= L ? 1 : 0);
  const std::string file = work + "/stream.twc";
  std::remove(file.c_str());
  vtkNew<vtkTWCWriter> writer;
  writer->SetInputConnection(source->GetOutputPort());
  writer->SetFileName(file.c_str());
  CHECK(writer->GetSegmentLength() ==
    (twc::DefaultSegmentFrames > 0 ? static_cast<int>(twc::DefaultSegmentFrames) : 64));
  writer->SetSegmentLength(L);
  CHECK(writer->GetStreaming() == vtkTWCWriter::STREAMING_AUTOMATIC);
  writer->SetStreaming(vtkTWCWriter::STREAMING_ALWAYS); // the sequence would fit in memory

  // A rate target, geometry only: the models of every segment, the coding,
  // the errors; each step asked once per pass, in order.
  writer->SetArrays(vtkTWCWriter::ARRAYS_NONE);
  writer->SetRate(6);
  {
    ProgressLog log(writer);
    CHECK(writer->Write() == 1);
    CHECK(log.Good("streamed writer", 3 * T / 2));
  }
  std::printf("stream: rate 6: %lld bytes, %.4f bpvf, %d segments, %d passes, KG %.5f %%, max %.5g\n",
    static_cast<long long>(writer->GetFileBytes()), writer->GetBitsPerVertexPerFrame(),
    writer->GetWrittenSegments(), writer->GetInputPasses(), writer->GetWrittenKGError(),
    writer->GetWrittenMaxError());
  CHECK(writer->GetInputPasses() == 3);
  CHECK(EachStep(source, 3));
  CHECK(std::abs(writer->GetBitsPerVertexPerFrame() / 6 - 1) < 0.03);
  {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    CHECK(writer->GetFileBytes() == static_cast<long long>(in.tellg()));
    const twc::FileDecoder decoder(file);
    CHECK(decoder.versionMajor() == twc::format::GroupedMajor);
    CHECK(static_cast<int>(decoder.numSegments()) == writer->GetWrittenSegments());
    CHECK(decoder.numSegments() == static_cast<std::size_t>(segments) && segments == 5);
    CHECK(decoder.header().numFrames == static_cast<std::uint64_t>(T));
  }

  // The reader: one decode per new segment, in either direction.
  vtkNew<vtkTWCReader> reader;
  reader->SetFileName(file.c_str());
  reader->UpdateInformation();
  vtkInformation* info = reader->GetOutputInformation(0);
  CHECK(info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()) == T);
  CHECK(reader->GetNumberOfSegments() == segments && reader->GetSegmentLength() == L);
  CHECK(reader->GetNumberOfDecodes() == 0);
  CHECK(reader->GetSegmentCacheSize() == 2);
  vtkCellArray* polys = nullptr;
  vtkMTimeType polysTime = 0;
  std::vector<vtkSmartPointer<vtkPolyData>> decoded;
  for (int k = 0; k < T; ++k)
  {
    reader->UpdateTimeStep(source->Time(k));
    vtkPolyData* out = Output(reader);
    CHECK(out->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) == source->Time(k));
    CHECK(Field(out, "TWCOriginalFrame") == k);
    CHECK(std::abs(Field(out, "TWCRate") - writer->GetBitsPerVertexPerFrame()) < 1e-12);
    if (k == 0)
    {
      polys = out->GetPolys();
      polysTime = polys->GetMTime();
    }
    // The same cell objects in every segment.
    CHECK(out->GetPolys() == polys && polys->GetMTime() == polysTime);
    CHECK(reader->GetNumberOfCachedSegments() <= 2);
    vtkNew<vtkPolyData> copy;
    copy->DeepCopy(out);
    decoded.emplace_back(copy);
  }
  std::printf("stream: reader: %d steps in order, %d decodes\n", T, reader->GetNumberOfDecodes());
  CHECK(reader->GetNumberOfDecodes() == segments);
  // Back through the last two segments: cached.
  for (int k = T - 1; k >= (segments - 2) * L; --k)
  {
    reader->UpdateTimeStep(source->Time(k));
  }
  CHECK(reader->GetNumberOfDecodes() == segments);
  // Into the first segment again: decoded again, once.
  reader->UpdateTimeStep(source->Time(3));
  reader->UpdateTimeStep(source->Time(5));
  CHECK(reader->GetNumberOfDecodes() == segments + 1);
  // With a cache of one segment, going back and forth across a boundary decodes each time.
  reader->SetSegmentCacheSize(1);
  const int before = reader->GetNumberOfDecodes();
  for (int i = 0; i < 3; ++i)
  {
    reader->UpdateTimeStep(source->Time(L - 1));
    reader->UpdateTimeStep(source->Time(L));
  }
  CHECK(reader->GetNumberOfCachedSegments() == 1);
  CHECK(reader->GetNumberOfDecodes() == before + 5); // segment 0 was the one cached
  reader->SetSegmentCacheSize(2);
  // The steps read are those the writer measured: the error filter over them.
  {
    vtkNew<vtkTemporalErrorFilter> error;
    error->SetInputConnection(reader->GetOutputPort());
    error->SetReferenceConnection(source->GetOutputPort());
    error->Update();
    std::printf("stream: error filter KG %.6f %%, max %.6g\n", error->GetKGErrorValue(),
      error->GetMaxErrorValue());
    CHECK(std::abs(error->GetKGErrorValue() / writer->GetWrittenKGError() - 1) < 1e-9);
    CHECK(std::abs(error->GetMaxErrorValue() - writer->GetWrittenMaxError()) < 1e-12);
  }

  // A reduced frame rate: 1 detail level of 4 in every segment.
  reader->SetDetailLevels(1);
  reader->UpdateInformation();
  {
    const twc::FileDecoder decoder(file);
    twc::DecoderOptions options;
    options.detailLevels = 1;
    const twc::DecodeResult all = decoder.decodeFrames(0, T, options);
    const int n = info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    std::printf("stream: detail levels 1: %d steps of %d\n", n, T);
    CHECK(n == static_cast<int>(all.originalFrames.size()));
    const double* times = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    for (int m = 0; m < n && m < static_cast<int>(all.originalFrames.size()); m += 3)
    {
      CHECK(times[m] == source->Time(static_cast<int>(all.originalFrames[m])));
      reader->UpdateTimeStep(times[m]);
      CHECK(Field(Output(reader), "TWCOriginalFrame") == all.originalFrames[m]);
    }
  }
  reader->SetDetailLevels(-1);

  // With the arrays and a KG target: the arrays found to change (Temperature)
  // or not (Material) in the first pass, and back exactly.
  source->Requests.clear();
  writer->SetArrays(vtkTWCWriter::ARRAYS_ALL);
  writer->SetTargetMode(vtkTWCWriter::TARGET_KG_ERROR);
  writer->SetKGError(0.5);
  CHECK(writer->Write() == 1);
  std::printf("stream: arrays, KG 0.5 %%: %.4f bpvf, KG %.5f %%, %d passes\n",
    writer->GetBitsPerVertexPerFrame(), writer->GetWrittenKGError(), writer->GetInputPasses());
  CHECK(writer->GetInputPasses() == 3 && EachStep(source, 3));
  CHECK(writer->GetWrittenKGError() > 0 && writer->GetWrittenKGError() <= 0.5 * 1.05);
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.staticArrays().size() == 1 && decoder.staticArrays()[0].name == "Material");
    CHECK(decoder.timeVaryingArrays().size() == 1 &&
      decoder.timeVaryingArrays()[0].name == "Temperature");
  }
  {
    vtkNew<vtkTWCReader> arraysReader;
    arraysReader->SetFileName(file.c_str());
    for (int k : { 0, 40, 77, T - 1 })
    {
      arraysReader->UpdateTimeStep(source->Time(k));
      vtkPolyData* out = Output(arraysReader);
      vtkDataArray* temperature = out->GetPointData()->GetArray("Temperature");
      vtkDataArray* material = out->GetCellData()->GetArray("Material");
      CHECK(temperature && material);
      if (temperature && material)
      {
        CHECK(temperature->GetTuple1(7) == static_cast<float>(100 * k + 7));
        CHECK(material->GetTuple1(0) == 0 && material->GetTuple1(2) == 1);
      }
    }
  }
  // A rate target with an array that changes: planned again once the first
  // pass has found it (its bytes count in the rate), four passes; also with
  // Static only, which drops it (the first plan counted it once).
  source->Requests.clear();
  writer->SetTargetMode(vtkTWCWriter::TARGET_RATE);
  writer->SetRate(40);
  CHECK(writer->Write() == 1);
  std::printf("stream: arrays, rate 40: %.4f bpvf, %d passes\n", writer->GetBitsPerVertexPerFrame(),
    writer->GetInputPasses());
  CHECK(writer->GetInputPasses() == 4 && EachStep(source, 4));
  CHECK(std::abs(writer->GetBitsPerVertexPerFrame() / 40 - 1) < 0.03);
  source->Requests.clear();
  writer->SetArrays(vtkTWCWriter::ARRAYS_STATIC);
  writer->SetRate(6);
  CHECK(writer->Write() == 1);
  CHECK(writer->GetInputPasses() == 4 && EachStep(source, 4));
  CHECK(std::abs(writer->GetBitsPerVertexPerFrame() / 6 - 1) < 0.03);
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.staticArrays().size() == 1 && decoder.timeVaryingArrays().empty());
  }

  // A step target without arrays: one pass to code, one to measure; none
  // to measure when told not to.
  source->Requests.clear();
  writer->SetArrays(vtkTWCWriter::ARRAYS_NONE);
  writer->SetTargetMode(vtkTWCWriter::TARGET_MAX_ERROR);
  writer->SetMaxError(0.002);
  CHECK(writer->Write() == 1);
  std::printf("stream: max error 0.002: %.4f bpvf, max %.6g, %d passes\n",
    writer->GetBitsPerVertexPerFrame(), writer->GetWrittenMaxError(), writer->GetInputPasses());
  CHECK(writer->GetInputPasses() == 2 && EachStep(source, 2));
  CHECK(writer->GetWrittenMaxError() > 0 && writer->GetWrittenMaxError() <= 0.002);
  source->Requests.clear();
  writer->SetMeasureErrors(0);
  CHECK(writer->Write() == 1);
  CHECK(writer->GetInputPasses() == 1 && EachStep(source, 1));
  CHECK(writer->GetWrittenKGError() == -1 && writer->GetWrittenMaxError() == -1);
  writer->SetMeasureErrors(1);

  // A step that breaks the mesh, in the middle of the coding pass: an error
  // that names it, and the file written before is left as it was.
  std::ifstream good(file, std::ios::binary);
  const std::string goodBytes((std::istreambuf_iterator<char>(good)), std::istreambuf_iterator<char>());
  source->ChangeCellsAtStep = 100;
  source->Modified();
  {
    ErrorLog log(writer);
    CHECK(writer->Write() == 0);
    std::printf("stream: errors: %s", log.Text.c_str());
    CHECK(log.Has("Time step 100") && log.Has("same points and cells"));
  }
  std::ifstream after(file, std::ios::binary);
  const std::string afterBytes((std::istreambuf_iterator<char>(after)), std::istreambuf_iterator<char>());
  CHECK(afterBytes == goodBytes);
  // And a write after the error starts afresh.
  source->ChangeCellsAtStep = -1;
  source->Modified();
  source->Requests.clear();
  CHECK(writer->Write() == 1);
  CHECK(EachStep(source, 2));

  // One segment is gathered as before segments, in one pass: 40 steps in
  // segments of 32 (the remainder of 8 joins), and 150 with Segment Length 0.
  source->NumberOfSteps = 40;
  source->Modified();
  source->Requests.clear();
  CHECK(writer->Write() == 1);
  CHECK(writer->GetWrittenSegments() == 1 && writer->GetInputPasses() == 1 && EachStep(source, 1));
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.versionMajor() == twc::format::GroupedMajor && decoder.numSegments() == 1 &&
      decoder.header().numFrames == 40);
  }
  // Automatic gathers what fits in memory: several segments, in one pass.
  source->NumberOfSteps = T;
  source->Modified();
  source->Requests.clear();
  writer->SetStreaming(vtkTWCWriter::STREAMING_AUTOMATIC);
  CHECK(writer->Write() == 1);
  CHECK(writer->GetWrittenSegments() == 5 && writer->GetInputPasses() == 1 && EachStep(source, 1));
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.versionMajor() == twc::format::GroupedMajor && decoder.numSegments() == 5);
  }
  writer->SetSegmentLength(0);
  writer->SetTargetMode(vtkTWCWriter::TARGET_RATE);
  CHECK(writer->Write() == 1);
  CHECK(writer->GetWrittenSegments() == 1 && writer->GetInputPasses() == 1);
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.versionMajor() == twc::format::GroupedMajor && decoder.numSegments() == 1);
  }
  // The binary band coder: the 1.0 file earlier releases read, at the rate.
  writer->SetBandCoder(vtkTWCWriter::BAND_CODER_BINARY);
  CHECK(writer->Write() == 1);
  {
    const twc::FileDecoder decoder(file);
    CHECK(decoder.versionMajor() == 1);
    CHECK(std::abs(writer->GetBitsPerVertexPerFrame() / writer->GetRate() - 1) < 0.03);
  }
  writer->SetBandCoder(vtkTWCWriter::BAND_CODER_GROUPED);
  return 0;
}

} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::fprintf(stderr, "usage: twc_vtk_tests CASE WORKDIR\n");
    return 2;
  }
  const std::string which = argv[1], work = argv[2];
  const std::map<std::string, std::function<int()>> cases = {
    { "gather", TestGather },
    { "roundtrip", TestRoundTrip },
    { "subbands", TestSubbands },
    { "quantize", TestQuantize },
    { "fanout", TestFanOut },
    { "writer", [&] { return TestWriter(work); } },
    { "errors", [&] { return TestErrors(work); } },
    { "outlier", [&] { return TestOutlier(work); } },
    { "progress", [&] { return TestProgress(work); } },
    { "stream", [&] { return TestStream(work); } },
  };
  const auto found = cases.find(which);
  if (found == cases.end())
  {
    std::fprintf(stderr, "unknown case %s\n", which.c_str());
    return 2;
  }
  found->second();
  if (Failures)
  {
    std::fprintf(stderr, "%d check(s) failed\n", Failures);
    return 1;
  }
  std::printf("%s: all checks passed\n", which.c_str());
  return 0;
}
