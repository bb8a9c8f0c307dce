// DICOM SEG files for the tests, through DCMTK's dcmseg (the only test file that sees DCMTK).
#include "dicom_seg_writer.h"

#include <dcmtk/config/osconfig.h>  // first, as DCMTK asks
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <dcmtk/dcmfg/fgfracon.h>
#include <dcmtk/dcmfg/fgpixmsr.h>
#include <dcmtk/dcmfg/fgplanor.h>
#include <dcmtk/dcmfg/fgplanpo.h>
#include <dcmtk/dcmfg/fgseg.h>
#include <dcmtk/dcmiod/cielabutil.h>
#include <dcmtk/dcmiod/iodmacro.h>
#include <dcmtk/dcmseg/segdoc.h>
#include <dcmtk/dcmseg/segment.h>
#include <dcmtk/oflog/oflog.h>

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace fabrica::test {
namespace {

void check(const OFCondition& c, const char* what) {
  if (c.bad()) throw std::runtime_error(std::string(what) + ": " + c.text());
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

}  // namespace

void write_dicom_seg(const std::filesystem::path& path, const SegSpec& spec) {
  OFLog::configure(OFLogger::OFF_LOG_LEVEL);  // its errors come back as conditions
  IODGeneralEquipmentModule::EquipmentInfo equipment("Fabrica tests", "dicom_seg_writer", "1", "1");
  ContentIdentificationMacro content("1", "SEGMENTATION", "phantom", "Fabrica^Tests");
  DcmSegmentation* raw = nullptr;
  if (spec.fractional)
    check(DcmSegmentation::createFractionalSegmentation(
              raw, static_cast<Uint16>(spec.rows), static_cast<Uint16>(spec.cols),
              DcmSegTypes::SFT_OCCUPANCY, 255, equipment, content),
          "createFractionalSegmentation");
  else
    check(DcmSegmentation::createBinarySegmentation(raw, static_cast<Uint16>(spec.rows),
                                                    static_cast<Uint16>(spec.cols), equipment,
                                                    content),
          "createBinarySegmentation");
  std::unique_ptr<DcmSegmentation> seg(raw);
  seg->getPatient().setPatientName("Phantom^Test");
  seg->getPatient().setPatientID("1");
  seg->getStudy().setStudyID("1");
  seg->getSeries().setSeriesNumber("1");
  seg->getFrameOfReference().setFrameOfReferenceUID("2.25.1234567890123456789");

  for (const SegSpec::Segment& s : spec.segments) {
    DcmSegment* segment = nullptr;
    check(
        DcmSegment::create(segment, s.name.c_str(), CodeSequenceMacro("85756007", "SCT", "Tissue"),
                           CodeSequenceMacro("10200004", "SCT", "Liver"), DcmSegTypes::SAT_MANUAL),
        "DcmSegment::create");
    double L = 0, a = 0, b = 0;
    IODCIELabUtil::rgb2DicomLab(L, a, b, s.rgb[0] / 255.0, s.rgb[1] / 255.0, s.rgb[2] / 255.0);
    check(segment->setRecommendedDisplayCIELabValue(static_cast<Uint16>(L + 0.5),
                                                    static_cast<Uint16>(a + 0.5),
                                                    static_cast<Uint16>(b + 0.5)),
          "setRecommendedDisplayCIELabValue");
    Uint16 n = 0;
    check(seg->addSegment(segment, n), "addSegment");
  }

  FGPixelMeasures measures;
  check(measures.setPixelSpacing(
            (number(spec.between_rows) + "\\" + number(spec.between_columns)).c_str()),
        "setPixelSpacing");
  if (spec.between_slices > 0) {
    check(measures.setSliceThickness(number(spec.between_slices).c_str()), "setSliceThickness");
    check(measures.setSpacingBetweenSlices(number(spec.between_slices).c_str()),
          "setSpacingBetweenSlices");
  }
  check(seg->addForAllFrames(measures), "addForAllFrames");
  FGPlaneOrientationPatient orientation;
  check(orientation.setImageOrientationPatient(
            number(spec.row.x).c_str(), number(spec.row.y).c_str(), number(spec.row.z).c_str(),
            number(spec.col.x).c_str(), number(spec.col.y).c_str(), number(spec.col.z).c_str()),
        "setImageOrientationPatient");
  check(seg->addForAllFrames(orientation), "addForAllFrames");

  Uint32 in_stack = 0;
  for (const SegSpec::Frame& f : spec.frames) {
    FGPlanePosPatient position;
    check(
        position.setImagePositionPatient(number(f.position.x).c_str(), number(f.position.y).c_str(),
                                         number(f.position.z).c_str()),
        "setImagePositionPatient");
    FGFrameContent frame_content;
    frame_content.setStackID("1");
    frame_content.setInStackPositionNumber(++in_stack);
    frame_content.setDimensionIndexValues(static_cast<Uint32>(f.segment), 0);
    frame_content.setDimensionIndexValues(in_stack, 1);
    FGSegmentation identification;
    check(identification.setReferencedSegmentNumber(static_cast<Uint16>(f.segment)),
          "setReferencedSegmentNumber");
    OFVector<FGBase*> groups;
    groups.push_back(&position);
    groups.push_back(&frame_content);
    groups.push_back(&identification);
    std::vector<Uint8> data(f.data.begin(), f.data.end());
    check(seg->addFrame(data.data(), static_cast<Uint16>(f.segment), groups), "addFrame");
  }
  IODMultiframeDimensionModule& dims = seg->getDimensions();
  const char* organisation = "2.25.98765432109876543210";
  check(dims.addDimensionIndex(DCM_ReferencedSegmentNumber, organisation,
                               DCM_SegmentIdentificationSequence, "segment"),
        "addDimensionIndex");
  check(dims.addDimensionIndex(DCM_ImagePositionPatient, organisation, DCM_PlanePositionSequence,
                               "position"),
        "addDimensionIndex");

  DcmFileFormat file;
  check(seg->writeDataset(*file.getDataset()), "writeDataset");
  if (spec.drop_positions) {
    DcmSequenceOfItems* frames = nullptr;
    check(file.getDataset()->findAndGetSequence(DCM_PerFrameFunctionalGroupsSequence, frames),
          "PerFrameFunctionalGroupsSequence");
    for (unsigned long k = 0; k < frames->card(); ++k)
      delete frames->getItem(k)->remove(DCM_PlanePositionSequence);
  }
  if (spec.number_of_frames >= 0)
    check(file.getDataset()->putAndInsertOFStringArray(
              DCM_NumberOfFrames, std::to_string(spec.number_of_frames).c_str()),
          "NumberOfFrames");
  check(file.saveFile(path.c_str(), EXS_LittleEndianExplicit), "saveFile");
}

}  // namespace fabrica::test
