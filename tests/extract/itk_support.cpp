#include "itk_support.h"

#include <itkBinaryErodeImageFilter.h>
#include <itkFlatStructuringElement.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMImageIOFactory.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>
#include <itkNumericSeriesFileNames.h>
#include <itkSubtractImageFilter.h>

#include <sstream>

namespace fabrica::test {
namespace {

void register_io() {
  static bool done = false;
  if (done) return;
  done = true;
  itk::NiftiImageIOFactory::RegisterOneFactory();
  itk::NrrdImageIOFactory::RegisterOneFactory();
  itk::MetaImageIOFactory::RegisterOneFactory();
  itk::GDCMImageIOFactory::RegisterOneFactory();
}

template <class Pixel, class Source>
typename itk::Image<Pixel, 3>::Pointer to_itk(const std::vector<Source>& values, const Grid& g) {
  using Image = itk::Image<Pixel, 3>;
  auto image = Image::New();
  typename Image::SizeType size;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType direction;
  const double flip[3] = {-1, -1, 1};  // RAS -> LPS
  for (int a = 0; a < 3; ++a) {
    size[a] = static_cast<itk::SizeValueType>(g.size[a]);
    spacing[a] = g.spacing[a];
    origin[a] = g.origin[a] * flip[a];
    for (int r = 0; r < 3; ++r) direction[r][a] = g.direction[a][r] * flip[r];
  }
  image->SetRegions(typename Image::RegionType(size));
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  Pixel* buf = image->GetBufferPointer();
  for (std::size_t n = 0; n < values.size(); ++n) buf[n] = static_cast<Pixel>(values[n]);
  return image;
}

}  // namespace

std::vector<std::int64_t> itk_shell(const std::vector<std::int32_t>& labels, const Grid& grid,
                                    std::int32_t label) {
  using Image = itk::Image<unsigned char, 3>;
  std::vector<unsigned char> mask(labels.size());
  for (std::size_t n = 0; n < labels.size(); ++n) mask[n] = labels[n] == label;
  auto image = to_itk<unsigned char>(mask, grid);
  using SE = itk::FlatStructuringElement<3>;
  SE::RadiusType radius;
  radius.Fill(1);
  auto erode = itk::BinaryErodeImageFilter<Image, Image, SE>::New();
  erode->SetInput(image);
  erode->SetKernel(SE::Box(radius));
  erode->SetForegroundValue(1);
  erode->SetBackgroundValue(0);
  erode->SetBoundaryToForeground(false);
  auto subtract = itk::SubtractImageFilter<Image, Image, Image>::New();
  subtract->SetInput1(image);
  subtract->SetInput2(erode->GetOutput());
  subtract->Update();
  const unsigned char* out = subtract->GetOutput()->GetBufferPointer();
  std::vector<std::int64_t> shell;
  for (std::size_t n = 0; n < labels.size(); ++n)
    if (out[n]) shell.push_back(static_cast<std::int64_t>(n));
  return shell;
}

void itk_write(const std::vector<std::int32_t>& labels, const Grid& grid,
               const std::filesystem::path& path,
               const std::map<std::string, std::string>& metadata) {
  register_io();
  auto image = to_itk<short>(labels, grid);
  for (const auto& [k, v] : metadata)
    itk::EncapsulateMetaData<std::string>(image->GetMetaDataDictionary(), k, v);
  auto writer = itk::ImageFileWriter<itk::Image<short, 3>>::New();
  writer->SetInput(image);
  writer->SetFileName(path.string());
  writer->Update();
}

void itk_write_float(const std::vector<float>& values, const Grid& grid,
                     const std::filesystem::path& path) {
  register_io();
  auto writer = itk::ImageFileWriter<itk::Image<float, 3>>::New();
  writer->SetInput(to_itk<float>(values, grid));
  writer->SetFileName(path.string());
  writer->Update();
}

void itk_write_dicom(const std::vector<std::int32_t>& labels, const Grid& grid,
                     const std::filesystem::path& folder) {
  register_io();
  using Image3 = itk::Image<short, 3>;
  using Image2 = itk::Image<short, 2>;
  auto image = to_itk<short>(labels, grid);
  auto gdcm = itk::GDCMImageIO::New();
  std::filesystem::create_directories(folder);
  auto names = itk::NumericSeriesFileNames::New();
  names->SetStartIndex(0);
  names->SetEndIndex(grid.size[2] - 1);
  names->SetIncrementIndex(1);
  names->SetSeriesFormat((folder / "slice%03d.dcm").string());

  // Per-slice headers: the geometry GDCM needs to put the slices back in place.
  std::vector<itk::MetaDataDictionary> dicts(grid.size[2]);
  std::vector<itk::MetaDataDictionary*> dict_ptrs;
  const auto dir = image->GetDirection();
  std::ostringstream orient;
  orient << dir[0][0] << "\\" << dir[1][0] << "\\" << dir[2][0] << "\\" << dir[0][1] << "\\"
         << dir[1][1] << "\\" << dir[2][1];
  const std::string study = "1.2.826.0.1.3680043.2.1125.1.1",
                    series = "1.2.826.0.1.3680043.2.1125.1.2";
  for (std::int64_t k = 0; k < grid.size[2]; ++k) {
    auto& d = dicts[k];
    Image3::IndexType index{{0, 0, static_cast<itk::IndexValueType>(k)}};
    Image3::PointType p;
    image->TransformIndexToPhysicalPoint(index, p);
    std::ostringstream pos;
    pos << p[0] << "\\" << p[1] << "\\" << p[2];
    itk::EncapsulateMetaData<std::string>(d, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(d, "0020|000d", study);
    itk::EncapsulateMetaData<std::string>(d, "0020|000e", series);
    itk::EncapsulateMetaData<std::string>(d, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0020|0032", pos.str());
    itk::EncapsulateMetaData<std::string>(d, "0020|0037", orient.str());
    itk::EncapsulateMetaData<std::string>(d, "0018|0050", std::to_string(grid.spacing[2]));
    std::ostringstream ps;
    ps << grid.spacing[1] << "\\" << grid.spacing[0];
    itk::EncapsulateMetaData<std::string>(d, "0028|0030", ps.str());
    dict_ptrs.push_back(&d);
  }
  auto writer = itk::ImageSeriesWriter<Image3, Image2>::New();
  writer->SetInput(image);
  writer->SetImageIO(gdcm);
  writer->SetFileNames(names->GetFileNames());
  writer->SetMetaDataDictionaryArray(&dict_ptrs);
  writer->Update();
}

}  // namespace fabrica::test
